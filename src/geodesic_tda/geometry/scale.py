"""The length of a mesh: its geodesic diameter, or the square root of its area.

Signatures are compared across meshes of one category that come at different scales, so
diagrams and every length-valued feature are divided by a scale of their mesh
(:func:`mesh_scale`); dividing lengths by it is the same as scaling the mesh, since
``d_x`` scales linearly.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validation import as_choice, as_scale
from ..mesh import as_mesh
from ..persistence import MeshGraph, as_graph

__all__ = ["NORMALIZATIONS", "geodesic_diameter", "mesh_scale", "diameter_or"]

#: The scales :func:`mesh_scale` knows: the geodesic diameter, ``sqrt(area)``, none.
NORMALIZATIONS = ("diameter", "area", "none")


def geodesic_diameter(graph: MeshGraph, sweeps: int = 3) -> float:
    """Geodesic diameter by farthest-point sweeps from vertex 0 (a lower bound)."""
    best, start = 0.0, 0
    for _ in range(sweeps):
        d = graph.distances([start], n_threads=1)[0]
        d = np.where(np.isfinite(d), d, -1.0)
        far = int(np.argmax(d))
        if d[far] <= best:
            break
        best, start = float(d[far]), far
    return best


def mesh_scale(mesh: Any, normalize: str = "diameter") -> float:
    """The length that diagrams of ``mesh`` are divided by.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    normalize : {"diameter", "area", "none"}, default "diameter"
        ``sqrt`` of the surface area, the geodesic diameter (farthest-point
        sweeps on the edge graph), or ``1.0``.

    Returns
    -------
    float

    Examples
    --------
    >>> from geodesic_tda.geometry import mesh_scale
    >>> square = ([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> mesh_scale(square, "area"), mesh_scale(square, "none")
    (2.0, 1.0)
    >>> round(mesh_scale(square, "diameter"), 6)  # the diagonal edge
    2.828427
    """
    normalize = as_choice(normalize, NORMALIZATIONS, "normalize")
    if normalize == "none":
        return 1.0
    if normalize == "area":
        m = as_mesh(mesh)
        scale = np.sqrt(m.area())
    else:
        scale = geodesic_diameter(as_graph(mesh))
    if not np.isfinite(scale) or scale <= 0:
        raise ValueError(
            f"cannot normalize by {normalize!r}: the mesh's {normalize} is {scale} "
            "(a degenerate mesh); use normalize='none'"
        )
    return float(scale)



def diameter_or(mesh: Any, scale: Any) -> float:
    """``scale`` checked (a finite number > 0), or the geodesic diameter of ``mesh`` when
    it is None: the unit of the geometry features' lengths and radii."""
    scale = as_scale(scale)
    if scale is None:
        scale = mesh_scale(mesh, "diameter")
    return scale
