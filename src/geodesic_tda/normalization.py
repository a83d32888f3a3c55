"""Signatures: the geodesic persistence diagrams of a mesh's vertices divided by the
mesh's scale, so that meshes of one category at different sizes can be compared.

Dividing the pairs by a length of the mesh (:func:`~geodesic_tda.geometry.mesh_scale`:
the geodesic diameter, ``sqrt(area)`` or none) is the same as scaling the mesh, since
``d_x`` scales linearly. The set's metadata records ``normalize`` and ``scale``.
"""

from __future__ import annotations

from typing import Any

from .diagrams import DiagramSet
from .geometry.scale import mesh_scale
from .persistence import as_graph

__all__ = ["signatures", "normalized"]


def signatures(mesh: Any, basepoints: Any = None, *, normalize: str = "diameter", metric: str | None = None,
               **diagram_options: Any) -> DiagramSet:
    """The scale-normalized geodesic persistence diagrams of ``basepoints``.

    ``MeshGraph(mesh).diagrams(basepoints, **diagram_options)`` with every
    pair divided by :func:`mesh_scale` (``mesh, normalize``): the diagrams of
    the mesh scaled to unit area (or diameter). The set's metadata records
    ``normalize`` and ``scale``.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
        A :class:`MeshGraph` is reused as it is.
    basepoints : array_like of int, optional
        Default every vertex.
    normalize : {"diameter", "area", "none"}, default "diameter"
    metric : {"graph", "fmm"}, optional
        How distances are measured (:class:`~geodesic_tda.MeshGraph`); default the given
        graph's, or ``"graph"``.
    **diagram_options
        ``n_threads``, ``essential``, ``min_persistence``, ``max_pairs`` of
        :meth:`MeshGraph.diagrams` (``min_persistence`` is in the units of the
        mesh, before normalization).

    Returns
    -------
    DiagramSet

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.normalization import signatures
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    >>> f = [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]
    >>> a = signatures((v, f), [0], normalize="none")[0]
    >>> b = signatures((10 * v, f), [0], normalize="area")[0]
    >>> bool(np.allclose(b * np.sqrt(1.5 + np.sqrt(3) / 2), a))
    True
    """
    graph = as_graph(mesh, metric=metric)
    return normalized(graph.diagrams(basepoints, **diagram_options), mesh_scale(graph, normalize), normalize)


def normalized(ds: DiagramSet, scale: float, normalize: str) -> DiagramSet:
    """Raw diagrams ``ds`` divided by ``scale``, the metadata recording ``normalize`` and ``scale``."""
    return DiagramSet(ds.pairs / scale, ds.offsets, ds.basepoints, dict(ds.metadata, normalize=normalize, scale=scale))

