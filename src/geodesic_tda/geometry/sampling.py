"""Vertices spread over a surface, and each vertex's nearest one of them.

:func:`spread_sample` picks at most a given number of vertices spread evenly over the
surface (one per cell of the finest cubic grid that has few enough occupied cells);
:func:`geodesic_voronoi` gives every vertex its nearest seed along the edge graph (one
multi-source Dijkstra sweep). The segmenter signs a big mesh at such a sample and gives
every vertex the row of its nearest signed vertex (its ``signature_budget``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse.csgraph as csgraph
from scipy.spatial import cKDTree

from .._validation import as_basepoints, as_positive_int
from ..persistence import as_graph

__all__ = ["spread_sample", "geodesic_voronoi", "nearest_seed"]

_BISECTIONS = 40  # halvings of the grid's cell size interval (relative precision 2**-40)


def _cell_keys(V: np.ndarray, lo: np.ndarray, h: float) -> np.ndarray:
    q = np.floor((V - lo) / h).astype(np.int64)
    dims = q.max(axis=0) + 1
    return (q[:, 0] * dims[1] + q[:, 1]) * dims[2] + q[:, 2]


def spread_sample(mesh: Any, size: Any) -> np.ndarray:
    """At most ``size`` vertices of ``mesh`` spread over its surface, sorted.

    The vertices' bounding box is cut into cubic cells, as small as keeps at most ``size``
    of them occupied (bisection on the cell size); each occupied cell gives the vertex
    nearest to the mean of its vertices (ties to the smaller position, then index). A connected component
    left without a vertex then gives its vertex nearest to its own mean, so the sample may
    exceed ``size`` by the number of such components. A mesh of at most ``size`` vertices
    gives all of them. The sample depends on the vertex positions, not on their order.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    size : int
        ``>= 1``.

    Returns
    -------
    ndarray of int64
        Vertex indices, increasing.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.geometry import spread_sample
    >>> from geodesic_tda.datasets import make_humanoid
    >>> lm = make_humanoid(2000, seed=1)
    >>> s = spread_sample(lm, 300)
    >>> len(s) <= 300, bool(np.all(np.diff(s) > 0))
    (True, True)
    """
    graph = as_graph(mesh, "mesh")
    size = as_positive_int(size, "size")
    n = graph.n_vertices
    if n <= size:
        return np.arange(n, dtype=np.int64)
    V = np.asarray(graph.mesh.vertices, dtype=np.float64)
    lo = V.min(axis=0)
    extent = float((V.max(axis=0) - lo).max())
    if extent <= 0:  # every vertex at one point: the component rule below picks
        keys = np.zeros(n, dtype=np.int64)
    else:
        small, big = extent * 1e-9, extent * 2.0  # big: one cell holds every vertex
        for _ in range(_BISECTIONS):
            mid = np.sqrt(small * big)
            if np.unique(_cell_keys(V, lo, mid)).size > size:
                small = mid
            else:
                big = mid
        keys = _cell_keys(V, lo, big)
    chosen = _nearest_to_mean(V, keys)
    comp = graph.components
    missing = np.setdiff1d(np.unique(comp), comp[chosen])
    if missing.size:
        member = np.isin(comp, missing)
        extra = np.flatnonzero(member)[_nearest_to_mean(V[member], comp[member])]
        chosen = np.concatenate([chosen, extra])
    return np.unique(chosen).astype(np.int64)


def _nearest_to_mean(V: np.ndarray, group: np.ndarray) -> np.ndarray:
    """Per group (any int labels), the index of its point nearest to the group's mean; ties
    go to the smaller position (x, then y, then z), then the smaller index. The means are
    summed in position order, so the choice does not depend on the points' order."""
    _, group = np.unique(group, return_inverse=True)
    group = group.ravel()
    order = np.lexsort((V[:, 2], V[:, 1], V[:, 0], group))
    starts = np.flatnonzero(np.r_[True, group[order][1:] != group[order][:-1]])
    mean = np.add.reduceat(V[order], starts, axis=0) / np.diff(np.r_[starts, len(V)])[:, None]
    d = ((V - mean[group]) ** 2).sum(axis=1)
    order = np.lexsort((np.arange(len(V)), V[:, 2], V[:, 1], V[:, 0], d, group))
    first = np.r_[True, group[order][1:] != group[order][:-1]]
    return order[first]


def geodesic_voronoi(mesh: Any, seeds: Any) -> tuple[np.ndarray, np.ndarray]:
    """The nearest seed of every vertex along the edge graph, and its distance.

    One multi-source Dijkstra sweep (``scipy.sparse.csgraph.dijkstra`` with
    ``min_only=True``).

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    seeds : array_like of int
        Vertex indices (repeats allowed).

    Returns
    -------
    nearest : ndarray of int64, shape (n_vertices,)
        Index into ``seeds`` of the nearest seed (the first of equal seeds),
        ``-1`` where no seed is reachable.
    distance : ndarray of float64, shape (n_vertices,)
        ``inf`` where no seed is reachable.

    Examples
    --------
    >>> from geodesic_tda.geometry import geodesic_voronoi
    >>> strip = ([[i, i % 2, 0] for i in range(6)], [[i, i + 1, i + 2] for i in range(4)])
    >>> geodesic_voronoi(strip, [0, 5])[0].tolist()
    [0, 0, 0, 1, 1, 1]
    """
    graph = as_graph(mesh, "mesh")
    seeds = as_basepoints(seeds, graph.n_vertices, "seeds")
    unique, first = np.unique(seeds, return_index=True)
    dist, _, src = csgraph.dijkstra(graph.to_scipy(), directed=False, indices=unique,
                                    return_predecessors=True, min_only=True)
    lookup = np.full(graph.n_vertices, -1, dtype=np.int64)
    lookup[unique] = first
    nearest = np.where(src >= 0, lookup[np.maximum(src, 0)], -1)
    return nearest.astype(np.int64), np.asarray(dist, dtype=np.float64)


def nearest_seed(mesh: Any, seeds: Any) -> np.ndarray:
    """Index into ``seeds`` of every vertex's nearest seed: along the edge graph
    (:func:`geodesic_voronoi`), or in space for a vertex whose component has no seed."""
    graph = as_graph(mesh, "mesh")
    seeds = as_basepoints(seeds, graph.n_vertices, "seeds")
    owner, _ = geodesic_voronoi(graph, seeds)
    lost = owner < 0
    if lost.any():
        V = np.asarray(graph.mesh.vertices)
        _, j = cKDTree(V[seeds]).query(V[lost])
        owner[lost] = j
    return owner
