"""The branches of a shape: persistence-based clusters of the distance from its centre.

Seen from its most central vertex, a shape is a trunk with branches: the
fingers of a hand, the limbs and head of a body. The geodesic distance ``f``
from the centre has a local maximum at the tip of each branch, and the
0-dimensional persistence of its superlevel sets (the signatures' own
filtration, seen from the centre) tells which maxima are tips and which are
noise. :func:`branch_labels` clusters the vertices the way
Chazal, Guibas, Oudot, Skraba, "Persistence-based clustering in Riemannian
manifolds" (2013) do: vertices are added by decreasing ``f``; a vertex with
no added neighbour starts a cluster, any other joins the cluster of its
highest added neighbour, and when a vertex joins two clusters the younger
one (lower peak) is merged into the elder if its peak rises less than
``persistence`` above the vertex; otherwise both stay, and the vertex's
level is where they first meet. Every vertex ends in the cluster of one
persistent tip; the trunk is shared among the branches it leads to.

:func:`branch_features` gives each vertex what its branch is: the tip's
place in the shape's principal frame, how far the tip is from the centre,
how long the branch is above its first meeting with another, and where the
vertex sits along it. All vertices of a finger share their tip's columns, so
a classifier sees the whole finger at once, not only the neighbourhood of
one point. :func:`branch_layout` tells where the branches sit around the
trunk: the geodesic distances between their bases, the vertices where they
leave it.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from .._validation import as_basepoints, as_positive_int
from ..persistence import as_graph
from .scale import diameter_or
from .shape import frame_features

__all__ = ["branch_labels", "branch_features", "branch_layout", "branch_names", "branch_of", "shape_centre"]

BRANCH_NAMES = ("tip_x", "tip_y", "tip_z", "tip_distance", "branch_length", "position", "distance")


def branch_names() -> list[str]:
    """The column names of :func:`branch_features`."""
    return list(BRANCH_NAMES)


def shape_centre(mesh: Any, n_landmarks: int = 64) -> int:
    """The vertex of least mean geodesic distance to ``n_landmarks`` vertices spread
    over the shape by farthest-point sampling: an estimate of the most central vertex,
    from ``n_landmarks + 1`` Dijkstra runs. On a mesh of several components, the
    largest one's (the sampling starts from the vertex farthest from its smallest
    vertex)."""
    graph = as_graph(mesh)
    k = as_positive_int(n_landmarks, "n_landmarks")
    n = graph.n_vertices
    if n == 0:
        raise ValueError("the mesh has no vertex")
    comp = graph.components
    big = int(np.argmax(np.bincount(comp)))
    first = int(np.flatnonzero(comp == big)[0])
    d0 = graph.distances([first], n_threads=1)[0]
    reach = np.isfinite(d0)
    source = int(np.argmax(np.where(reach, d0, -1.0)))
    nearest = np.full(n, np.inf)
    total = np.zeros(n)
    for _ in range(min(k, int(reach.sum()))):
        d = np.where(reach, graph.distances([source], n_threads=1)[0], 0.0)
        total += d
        nearest = np.minimum(nearest, d)
        source = int(np.argmax(np.where(reach, nearest, -1.0)))
    return int(np.argmin(np.where(reach, total, np.inf)))


def _as_persistence(persistence: Any) -> float:
    if isinstance(persistence, bool) or not isinstance(persistence, numbers.Real) or \
            not (np.isfinite(persistence) and persistence >= 0):
        raise ValueError(f"persistence must be a finite number >= 0, got {persistence!r}")
    return float(persistence)


def branch_labels(mesh: Any, f: Any, persistence: float) -> tuple[np.ndarray, np.ndarray]:
    """Persistence-based clusters of the superlevel sets of ``f`` (see the module notes).

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    f : array_like of float, shape (n_vertices,)
        Finite values.
    persistence : float
        Clusters whose peak rises less than this above the level where they meet an
        elder cluster are merged into it.

    Returns
    -------
    tip : ndarray of int64, shape (n_vertices,)
        The peak vertex of each vertex's cluster.
    meet : ndarray of float64, shape (n_vertices,)
        The level at which each vertex's cluster first meets another persistent
        cluster (the lowest value of ``f`` if it never does).

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.geometry import branch_labels
    >>> path = ([[i, 0, 0] for i in range(5)] + [[i, 1, 0] for i in range(5)],
    ...         [[i, i + 1, i + 5] for i in range(4)] + [[i + 1, i + 6, i + 5] for i in range(4)])
    >>> f = np.array([3, 1, 0, 1, 2, 3, 1, 0, 1, 2.5])   # two peaks at the ends, 0 between
    >>> tip, meet = branch_labels(path, f, persistence=1.0)
    >>> tip.tolist(), meet.tolist()
    ([0, 0, 0, 9, 9, 0, 0, 9, 9, 9], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    >>> branch_labels(path, f, persistence=3.0)[0].tolist()   # the lower peak is merged
    [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    """
    graph = as_graph(mesh)
    n = graph.n_vertices
    f = np.asarray(f, dtype=np.float64)
    if f.shape != (n,) or not np.all(np.isfinite(f)):
        raise ValueError(f"f must hold one finite value per vertex, shape ({n},), got shape {f.shape}"
                         + ("" if f.shape != (n,) else " with non-finite values"))
    tau = _as_persistence(persistence)
    A = graph.to_scipy().tocsr()
    indptr, indices = A.indptr.tolist(), A.indices.tolist()
    order = np.lexsort((np.arange(n), -f)).tolist()  # decreasing f, ties by index
    fl = f.tolist()
    parent = [-1] * n

    def find(x):
        root = x
        while parent[root] != root:
            root = parent[root]
        while parent[x] != root:
            parent[x], x = root, parent[x]
        return root

    low = float(f.min()) if n else 0.0
    meet: dict[int, float] = {}
    for v in order:
        best, up = -1, []
        for u in indices[indptr[v]:indptr[v + 1]]:
            if parent[u] >= 0:
                up.append(u)
                if best < 0 or fl[u] > fl[best] or (fl[u] == fl[best] and u < best):
                    best = u
        if best < 0:
            parent[v] = v
            continue
        parent[v] = find(best)
        for u in up:
            ru, rv = find(u), find(v)
            if ru == rv:
                continue
            # the elder has the higher peak (ties: the smaller vertex index)
            if fl[ru] > fl[rv] or (fl[ru] == fl[rv] and ru < rv):
                old, young = ru, rv
            else:
                old, young = rv, ru
            if fl[young] - fl[v] < tau:
                parent[young] = old
            else:
                meet.setdefault(young, fl[v])
                meet.setdefault(old, fl[v])
    tip = np.array([find(v) for v in range(n)], dtype=np.int64)
    level = np.array([meet.get(int(t), low) for t in tip], dtype=np.float64)
    return tip, level


def _clusters(graph, persistence, scale, centre):
    """(f, tip, meet, scale): the distance from ``centre`` (default :func:`shape_centre`;
    vertices it cannot reach count as 0) and its :func:`branch_labels` at ``persistence``
    times ``scale`` (default the geodesic diameter)."""
    scale = diameter_or(graph, scale)
    tau = _as_persistence(persistence)
    if centre is None:
        centre = shape_centre(graph)
    else:
        centre = int(as_basepoints([centre], graph.n_vertices, "centre")[0])
    f = graph.distances([centre], n_threads=1)[0]
    f[~np.isfinite(f)] = 0.0  # other components: as far as the centre itself
    tip, meet = branch_labels(graph, f, tau * scale)
    return f, tip, meet, scale


def branch_features(mesh: Any, vertices: Any = None, *, persistence: float = 0.05,
                    scale: float | None = None, centre: int | None = None) -> np.ndarray:
    """What branch each of ``vertices`` is on, seen from the shape's centre.

    The branches: :func:`branch_labels` of the geodesic distance ``f`` from
    ``centre`` (default :func:`shape_centre`), with ``persistence`` in units
    of ``scale``.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    vertices : array_like of int, optional
        Default every vertex.
    persistence : float, default 0.05
        Peaks rising less than this (times ``scale``) above where their cluster
        meets an elder one are not tips of their own.
    scale : float, optional
        The unit of length; default the geodesic diameter.
    centre : int, optional
        The vertex the distances are measured from. Vertices it cannot reach
        (other components) count as at distance 0.

    Returns
    -------
    ndarray, shape (len(vertices), 7)
        Columns :func:`branch_names`: the tip's coordinates in the principal
        frame (:func:`~geodesic_tda.shape.frame_features`), the tip's distance
        from the centre, the branch's length above its meeting level, the
        vertex's position along the branch (0 at the meeting level, 1 at the
        tip, negative on the trunk below it) and the vertex's own distance
        from the centre; lengths over ``scale``.
    """
    graph = as_graph(mesh)
    idx = as_basepoints(vertices, graph.n_vertices, "vertices")
    f, tip, meet, scale = _clusters(graph, persistence, scale, centre)
    tip, meet, fv = tip[idx], meet[idx], f[idx]
    tips, inverse = np.unique(tip, return_inverse=True)
    coords = frame_features(graph, tips, scale=scale)[:, :3][inverse]
    ft = f[tip]
    length = ft - meet
    position = (fv - meet) / np.where(length > 0, length, 1.0)
    return np.column_stack([coords, ft / scale, length / scale, position, fv / scale])


def branch_of(mesh: Any, *, persistence: float = 0.05, scale: float | None = None,
              centre: int | None = None) -> np.ndarray:
    """The branches of a shape as a vertex labelling: ``0 .. k-1`` for the vertices of
    each branch that lie above the level where it first meets another (a finger, a
    limb), ``-1`` for the trunk below those levels (and for a shape of one branch).
    The clustering of :func:`branch_features` (same ``persistence``, ``scale`` and
    ``centre``); branches are numbered by their tip vertex.
    """
    return _branches(as_graph(mesh), persistence, scale, centre)[0]


def _branches(graph, persistence, scale, centre):
    """(:func:`branch_of`'s labelling, the distance from the centre)."""
    f, tip, meet, _ = _clusters(graph, persistence, scale, centre)
    tips, index = np.unique(tip, return_inverse=True)
    out = np.where(f >= meet, index.reshape(-1), -1).astype(np.int64)
    if tips.size < 2:
        out[:] = -1
    return out, f


def branch_layout(mesh: Any, *, persistence: float = 0.05, scale: float | None = None,
                  centre: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """How the branches sit around the trunk: :func:`branch_of` and the geodesic
    distances between the branches' bases.

    A branch's base is its vertex nearest the centre, where it leaves the trunk
    (the web between two fingers). The distances between bases say which
    branch is next to which (on a hand the thumb's base is next to the index
    finger's, far from the little finger's) whatever the branches' lengths;
    divided by their median over the pairs, they are also free of the shape's
    size and of how long the trunk is (a hand with a long or a short wrist).

    Returns
    -------
    branch : ndarray of int64, shape (n_vertices,)
        :func:`branch_of` (same parameters).
    distances : ndarray of float64, shape (k, k)
        For ``k`` branches, the geodesic distance between the bases of branches
        ``i`` and ``j`` over the median of those distances for ``i != j`` (0 on
        the diagonal; empty for fewer than two branches).

    Examples
    --------
    >>> import numpy as np
    >>> import geodesic_tda as gt
    >>> from geodesic_tda.geometry import branch_layout
    >>> branch, dist = branch_layout(gt.datasets.make_humanoid(2000, seed=0))
    >>> int(branch.max()) + 1, dist.shape   # head, arms, legs
    (5, (5, 5))
    >>> float(np.median(dist[dist > 0]))
    1.0
    """
    graph = as_graph(mesh)
    branch, f = _branches(graph, persistence, scale, centre)
    k = int(branch.max()) + 1
    if k < 2:
        return branch, np.zeros((0, 0))
    order = np.lexsort((f, branch))  # by branch, then distance from the centre
    first = np.searchsorted(branch[order], np.arange(k))
    bases = order[first]
    d = graph.distances(bases, n_threads=1)[:, bases]
    d = np.minimum(d, d.T)  # the same distance both ways, to the last bit
    off = d[~np.eye(k, dtype=bool)]
    off = off[np.isfinite(off)]  # branches on other components: infinitely far
    med = float(np.median(off)) if off.size else 1.0
    return branch, d / (med if med > 0 else 1.0)
