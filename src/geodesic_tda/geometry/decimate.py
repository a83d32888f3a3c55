"""Quadric error edge collapse: a smaller copy of a mesh, and where each vertex went.

:func:`decimate` keeps about a given number of vertices (Garland and Heckbert's quadric
error metric, through ``fast-simplification`` or a NumPy fallback), with the map from each
original vertex to the vertex it was collapsed into (:class:`Decimation`), so values
computed on the small mesh reach every vertex of the original.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from .._validation import as_choice
from .._validation import describe as _describe
from ..mesh import Mesh, as_mesh

__all__ = ["DECIMATION_BACKENDS", "vertex_count", "Decimation", "decimate"]

#: The implementations of :func:`decimate`.
DECIMATION_BACKENDS = ("auto", "fast-simplification", "numpy")


def vertex_count(size: Any, n: int, name: str = "size") -> int:
    """A vertex count from an int >= 1 (at most ``n``) or a fraction in (0, 1] of ``n``;
    ``name`` is the argument's name in the error."""
    if isinstance(size, bool) or not isinstance(size, numbers.Real):
        raise TypeError(f"{name} must be an int >= 1 (vertices) or a fraction in (0, 1], got {_describe(size)}")
    if isinstance(size, numbers.Integral):
        if size < 1:
            raise ValueError(f"{name} must be an int >= 1 (vertices) or a fraction in (0, 1], got {size}")
        return min(int(size), n)
    if not (np.isfinite(size) and 0 < size <= 1):
        raise ValueError(f"{name} must be an int >= 1 (vertices) or a fraction in (0, 1], got {size}")
    return max(1, int(round(float(size) * n)))


@dataclass(frozen=True)
class Decimation:
    """A decimated mesh and where each vertex of the original went.

    Attributes
    ----------
    mesh : Mesh
        The small mesh: no unused vertex, no face with a repeated vertex, no
        repeated face.
    vertex_map : ndarray of int64, shape (n_original,)
        The small vertex each original vertex was collapsed into.
    """

    mesh: Mesh
    vertex_map: np.ndarray

    @property
    def n_vertices(self) -> int:
        return self.mesh.n_vertices


def decimate(mesh: Any, size: Any, *, backend: str = "auto", aggressiveness: float = 7.0) -> Decimation:
    """Quadric error edge collapse to about ``size`` vertices.

    Garland and Heckbert's quadric error metric, through the
    ``fast-simplification`` package (Fast-Quadric-Mesh-Simplification, MIT;
    ``pip install fast-simplification``) when it is installed, else a plain
    NumPy implementation (a heap of edge collapses to each edge's quadric
    minimum, refusing collapses that would make the surface non-manifold
    or turn a face over; about 20x slower). The collapse history gives the
    small vertex each original vertex went to (:attr:`Decimation.vertex_map`).
    Faces that collapsed to a repeated vertex or repeat another face, and
    vertices no face uses, are dropped (their original vertices go to the
    nearest kept vertex in space).

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    size : int or float
        Vertices to keep: an int, or a fraction in ``(0, 1]`` of the mesh's.
        The result is within a few vertices of it on closed meshes (the
        target is set in faces, ``n_faces * size / n_vertices``).
    backend : {"auto", "fast-simplification", "numpy"}, default "auto"
        ``"auto"``: ``fast-simplification`` if it can be imported.
    aggressiveness : float, default 7.0
        ``fast-simplification``'s ``agg`` (0 slow and careful ... 10 fast).

    Returns
    -------
    Decimation

    Examples
    --------
    >>> from geodesic_tda.datasets import make_humanoid
    >>> from geodesic_tda.geometry import decimate
    >>> h = make_humanoid(1000, seed=0)
    >>> d = decimate(h, 0.5)
    >>> abs(d.n_vertices - 0.5 * h.n_vertices) < 0.02 * h.n_vertices
    True
    >>> d.vertex_map.shape == (h.n_vertices,), int(d.vertex_map.max()) < d.n_vertices
    (True, True)
    """
    m = as_mesh(mesh, name="mesh")
    n = m.n_vertices
    target = vertex_count(size, n)
    if isinstance(aggressiveness, bool) or not isinstance(aggressiveness, numbers.Real) or \
            not 0 <= aggressiveness <= 10:
        raise ValueError(f"aggressiveness must be a number in [0, 10], got {aggressiveness!r}")
    if target >= n:
        return Decimation(m, np.arange(n, dtype=np.int64))
    if target < 4:
        raise ValueError(f"size must keep at least 4 vertices (a tetrahedron), got {target}")
    backend = as_choice(backend, DECIMATION_BACKENDS, "backend")
    if backend == "auto":
        try:
            import fast_simplification  # noqa: F401
            backend = "fast-simplification"
        except ImportError:
            backend = "numpy"
    if backend == "numpy":
        v, f, vmap = _quadric_collapse(m.vertices, m.faces, target)
        return _clean(v, f, vmap, m.name)
    try:
        import fast_simplification
    except ImportError:
        raise ImportError(
            "backend='fast-simplification' needs the package: pip install fast-simplification "
            "(or use backend='numpy')"
        ) from None
    target_faces = max(4, int(round(m.n_faces * target / n)))
    _, _, collapses = fast_simplification.simplify(
        np.array(m.vertices), np.array(m.faces), target_count=target_faces, agg=float(aggressiveness),
        return_collapses=True,
    )
    # Replaying the collapses ourselves gives the same mesh as simplify() (the same
    # optimal positions) plus the map from original to kept vertices.
    v, f, vmap = fast_simplification.replay_simplification(np.array(m.vertices), np.array(m.faces),
                                                           collapses)
    return _clean(np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64),
                  np.asarray(vmap, dtype=np.int64), m.name)


def _plane_quadrics(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Per-vertex sums of the area-weighted quadrics of the planes of their faces,
    plus, on open edges, of planes through the edge perpendicular to its face."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    normal = np.cross(b - a, c - a)
    twice_area = np.linalg.norm(normal, axis=1)
    unit = normal / np.maximum(twice_area, 1e-300)[:, None]
    planes = np.column_stack([unit, -(unit * a).sum(axis=1)])
    K = 0.5 * twice_area[:, None, None] * planes[:, :, None] * planes[:, None, :]
    Q = np.zeros((V.shape[0], 4, 4))
    for corner in range(3):
        np.add.at(Q, F[:, corner], K)
    # open edges: a heavy plane perpendicular to the face keeps the border in place
    half = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    owner = np.tile(np.arange(F.shape[0]), 3)
    _, inv, count = np.unique(half, axis=0, return_inverse=True, return_counts=True)
    border = count[inv.ravel()] == 1
    if border.any():
        e, fo = half[border], owner[border]
        d = V[e[:, 1]] - V[e[:, 0]]
        length = np.linalg.norm(d, axis=1)
        side = np.cross(d, unit[fo])
        side /= np.maximum(np.linalg.norm(side, axis=1), 1e-300)[:, None]
        pl = np.column_stack([side, -(side * V[e[:, 0]]).sum(axis=1)])
        KB = 10.0 * (length ** 2)[:, None, None] * pl[:, :, None] * pl[:, None, :]
        np.add.at(Q, e[:, 0], KB)
        np.add.at(Q, e[:, 1], KB)
    return Q


def _collapse_costs(Q: np.ndarray, V: np.ndarray, i: np.ndarray, j: np.ndarray):
    """Quadric cost and position of collapsing each edge (i, j): the quadric's minimum
    when its 3x3 part is well conditioned, else the best of both ends and the midpoint."""
    Qs = Q[i] + Q[j]
    A, b = Qs[:, :3, :3], Qs[:, :3, 3]
    cand = np.stack([V[i], V[j], 0.5 * (V[i] + V[j])], axis=1)  # (k, 3, 3)
    det = np.linalg.det(A)
    scale = np.einsum("kii->k", A) ** 3 + 1e-300
    good = np.abs(det) > 1e-10 * scale
    if good.any():
        x = np.linalg.solve(A[good], -b[good][:, :, None])[:, :, 0]
        cand = np.concatenate([cand, np.zeros((cand.shape[0], 1, 3))], axis=1)
        cand[good, 3] = x
        cand[~good, 3] = cand[~good, 2]
    h = np.concatenate([cand, np.ones(cand.shape[:2] + (1,))], axis=2)
    cost = np.einsum("kcp,kpq,kcq->kc", h, Qs, h)
    best = np.argmin(cost, axis=1)
    rows = np.arange(i.size)
    return np.maximum(cost[rows, best], 0.0), cand[rows, best], Qs


def _quadric_collapse(vertices: np.ndarray, faces: np.ndarray, target: int):
    """Garland-Heckbert edge collapse (pure NumPy + heapq), to ``target`` vertices.

    A collapse is refused when it would make the surface non-manifold (the
    edge's two ends share more neighbours than the edge has faces) or turn a
    face over. Returns the vertices (dead ones included), the live faces and
    the live vertex each original vertex went to.
    """
    import heapq

    V = np.array(vertices, dtype=np.float64)
    F = np.array(faces, dtype=np.int64)
    n = V.shape[0]
    Q = _plane_quadrics(V, F)
    vfaces: list[set] = [set() for _ in range(n)]
    for fi, tri in enumerate(F.tolist()):
        for u in tri:
            vfaces[u].add(fi)
    alive_face = np.ones(F.shape[0], dtype=bool)
    version = np.zeros(n, dtype=np.int64)
    parent = np.arange(n)
    edges = np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)
    cost, pos, _ = _collapse_costs(Q, V, edges[:, 0], edges[:, 1])
    # (cost, a, b, version of a, version of b, position): a popped entry whose versions
    # still match has its position and cost up to date
    heap = [(c, a, b, 0, 0, tuple(x)) for c, (a, b), x in zip(cost.tolist(), edges.tolist(), pos.tolist())]
    heapq.heapify(heap)

    def neighbours(u):
        return {w for fi in vfaces[u] for w in F[fi]} - {u}

    live = n
    while live > target and heap:
        _, a, b, va, vb, x = heapq.heappop(heap)
        if version[a] != va or version[b] != vb or version[a] < 0 or version[b] < 0:
            continue
        shared = vfaces[a] & vfaces[b]
        na, nb = neighbours(a), neighbours(b)
        if not shared or len(na & nb) != len(shared) or len(na | nb) < 5:
            continue
        x = np.array(x)
        moved = np.array(sorted((vfaces[a] | vfaces[b]) - shared))
        if moved.size:
            tri = F[moved]
            before = V[tri]
            after = before.copy()
            after[(tri == a) | (tri == b)] = x
            n0 = np.cross(before[:, 1] - before[:, 0], before[:, 2] - before[:, 0])
            n1 = np.cross(after[:, 1] - after[:, 0], after[:, 2] - after[:, 0])
            if ((n0 * n1).sum(axis=1) <= 1e-12 * (n0 * n0).sum(axis=1)).any():
                continue
        # collapse b into a
        for fi in shared:
            alive_face[fi] = False
            for u in F[fi]:
                vfaces[u].discard(fi)
        for fi in vfaces[b]:
            row = F[fi]
            row[row == b] = a
            vfaces[a].add(fi)
        vfaces[b] = set()
        V[a], Q[a] = x, Q[a] + Q[b]
        parent[b] = a
        version[a] += 1
        version[b] = -1
        live -= 1
        ks = np.array(sorted(neighbours(a)))
        if ks.size:
            c, pos, _ = _collapse_costs(Q, V, np.full(ks.size, a), ks)
            for ck, k, xk in zip(c.tolist(), ks.tolist(), pos.tolist()):
                heapq.heappush(heap, (ck, a, k, int(version[a]), int(version[k]), tuple(xk)))
    root = parent.copy()
    while True:
        nxt = root[root]
        if np.array_equal(nxt, root):
            break
        root = nxt
    return V, F[alive_face], root


def _clean(v: np.ndarray, f: np.ndarray, vmap: np.ndarray, name: str | None) -> Decimation:
    """Drop degenerate and repeated faces and unused vertices; keep vmap valid."""
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    if f.shape[0] == 0:
        raise ValueError("decimation left no triangle: ask for more vertices")
    _, first = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
    f = f[np.sort(first)]
    used = np.zeros(v.shape[0], dtype=bool)
    used[f.ravel()] = True
    new = np.cumsum(used) - 1
    if not used[vmap].all():  # an original vertex whose image lost all its faces
        kept = np.flatnonzero(used)
        lost = ~used[vmap]
        _, j = cKDTree(v[kept]).query(v[vmap[lost]])
        vmap = vmap.copy()
        vmap[lost] = kept[j]
    small = Mesh(v[used], new[f], name=None if name is None else f"{name}-decimated")
    return Decimation(small, new[vmap].astype(np.int64))

