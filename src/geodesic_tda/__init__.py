"""geodesic-tda: stable topological signatures for points on 3D shapes.

Every vertex ``x`` of a triangle mesh gets the 0-dimensional persistence
diagram of the sublevel-set filtration of ``-d_x``, the negated geodesic
(edge-graph) distance from ``x`` (Carriere, Oudot, Ovsjanikov, SGP 2015).

The engine (:class:`MeshGraph`, :class:`DiagramSet`, :class:`Mesh`) is imported
with the package; the layers above it (``geometry``, ``normalization``, ``vectorize``,
``datasets``, ``segmentation``, ``transfer``, ``evaluate``, ``stats``, ``stability``,
``parallel``, ``cache``, ``plotting``), which pull in scikit-learn and matplotlib, load on
first use: ``gt.VertexSegmenter`` or ``gt.stats.mmd_test`` just work. ``ARCHITECTURE.md``
has the layers and how a mesh becomes labels.
"""

from importlib import import_module as _import_module
from importlib import metadata as _metadata

from .diagrams import DiagramSet
from .mesh import Mesh, MeshFileWarning, as_mesh, load_mesh
from .persistence import MeshGraph, SeveralComponentsWarning, geodesic_diagrams

try:
    __version__ = _metadata.version("geodesic-tda")
except _metadata.PackageNotFoundError:  # running from a source tree without install
    __version__ = "0+unknown"

_SUBMODULES = (
    "geometry",
    "normalization",
    "vectorize",
    "datasets",
    "plotting",
    "segmentation",
    "transfer",
    "evaluate",
    "stats",
    "stability",
    "parallel",
    "cache",
)
# name -> the submodule that defines it
_LAZY_NAMES = {
    "VertexSegmenter": "segmentation",
    "load_segmenter": "segmentation.persist",
    "signatures": "normalization",
    "predict_large": "transfer",
    "decimate": "transfer",
    "transfer_labels": "transfer",
    "compute_dataset": "parallel",
    "compute_to_disk": "parallel",
    "DiagramStore": "parallel",
    "DatasetResult": "parallel",
    "DiagramCache": "cache",
    "LabeledMesh": "datasets",
    "load_labeled_psb": "datasets",
    "make_humanoid": "datasets",
    "mmd_test": "stats",
    "diagram_distance": "stability",
    "local_shape_features": "geometry",
    "branch_features": "geometry",
}
# earlier top-level modules -> where they live now (gt.shape, gt.branches keep working)
_MOVED = {"shape": "geometry.shape", "branches": "geometry.branches"}

__all__ = [
    "DiagramSet",
    "Mesh",
    "MeshFileWarning",
    "MeshGraph",
    "SeveralComponentsWarning",
    "as_mesh",
    "geodesic_diagrams",
    "load_mesh",
    "__version__",
    *_SUBMODULES,
    *_LAZY_NAMES,
]


def __getattr__(name: str):
    if name in _SUBMODULES:
        module = _import_module(f".{name}", __name__)
    elif name in _MOVED:
        module = _import_module(f".{_MOVED[name]}", __name__)
    elif name in _LAZY_NAMES:
        module = getattr(_import_module(f".{_LAZY_NAMES[name]}", __name__), name)
    else:
        raise AttributeError(f"module 'geodesic_tda' has no attribute {name!r}")
    globals()[name] = module
    return module


def __dir__():
    return sorted(set(globals()) | set(__all__))
