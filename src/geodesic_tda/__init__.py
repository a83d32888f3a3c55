"""geodesic-tda: stable topological signatures for points on 3D shapes.

Every vertex ``x`` of a triangle mesh gets the 0-dimensional persistence
diagram of the sublevel-set filtration of ``-d_x``, the negated geodesic
(edge-graph) distance from ``x`` (Carriere, Oudot, Ovsjanikov, SGP 2015).
"""

from importlib import metadata as _metadata

from .diagrams import DiagramSet
from .mesh import Mesh, as_mesh, load_mesh
from .persistence import MeshGraph, SeveralComponentsWarning, geodesic_diagrams

try:
    __version__ = _metadata.version("geodesic-tda")
except _metadata.PackageNotFoundError:  # running from a source tree without install
    __version__ = "0+unknown"

__all__ = [
    "DiagramSet",
    "Mesh",
    "MeshGraph",
    "SeveralComponentsWarning",
    "as_mesh",
    "geodesic_diagrams",
    "load_mesh",
    "__version__",
]
