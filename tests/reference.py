"""Independent references for the engine, written from the definitions.

* The edge graph and its lengths, in plain numpy.
* Geodesic (graph) distances: ``scipy.sparse.csgraph.dijkstra``.
* Weighted distance profiles (quantiles inverting the weighted distribution
  function, weighted mean), by a plain sort and running sum; vertex areas by a
  loop over the faces.
* Labels against the argmax of reference scores, away from near-ties (where two
  floating-point computations of the same scores may round either way).
* H0 diagrams of the lower-star filtration of ``f = -d`` restricted to the
  reachable vertices: ``gudhi.SimplexTree`` (vertices at ``-d``, edges at the max
  of their ends, ``compute_persistence``) and, as a second reference on small
  meshes, a brute-force union-find written plainly in Python.

Nothing here imports the engine, so agreement with it means something.
"""

from __future__ import annotations

import gudhi
import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, dijkstra

__all__ = [
    "edge_graph",
    "adjacency",
    "reference_distances",
    "reference_n_components",
    "gudhi_diagram",
    "union_find_diagram",
    "sort_pairs",
    "assert_same_diagram",
    "vertex_areas",
    "weighted_profile",
    "near_ties",
    "assert_argmax_off_ties",
]


def edge_graph(vertices, faces) -> tuple[np.ndarray, np.ndarray]:
    """One undirected edge ``(i, j)``, ``i < j``, per distinct vertex pair of the
    faces (pairs of a repeated vertex are not edges), sorted lexicographically,
    with its Euclidean length."""
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    pairs = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    pairs = np.sort(pairs, axis=1)
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    edges = np.unique(pairs, axis=0).reshape(-1, 2)
    lengths = np.linalg.norm(vertices[edges[:, 0]] - vertices[edges[:, 1]], axis=1)
    return edges, lengths


def adjacency(vertices, faces) -> sp.csr_matrix:
    """The symmetric weighted adjacency matrix (explicit zeros are edges for csgraph)."""
    n = len(vertices)
    edges, lengths = edge_graph(vertices, faces)
    return sp.csr_matrix((lengths, (edges[:, 0], edges[:, 1])), shape=(n, n))


def reference_distances(vertices, faces, basepoints) -> np.ndarray:
    """``(k, n)`` graph distances from each basepoint, ``inf`` when unreachable."""
    return dijkstra(adjacency(vertices, faces), directed=False, indices=np.asarray(basepoints))


def reference_n_components(vertices, faces) -> int:
    """Connected components of the edge graph on all vertices (an unused vertex is
    a component of its own)."""
    return int(connected_components(adjacency(vertices, faces), directed=False)[0])


def sort_pairs(diagram) -> np.ndarray:
    """Pairs sorted by birth, then death (a canonical order to compare diagrams)."""
    d = np.asarray(diagram, dtype=np.float64).reshape(-1, 2)
    return d[np.lexsort((d[:, 1], d[:, 0]))]


def _close_essential(diagram: np.ndarray, essential: str, min_persistence: float) -> np.ndarray:
    """``"inf"`` keeps the essential class, ``"drop"`` drops it, ``"finite"`` closes it
    at 0.0, after which it is a finite pair like the others: dropped when its
    persistence is <= ``min_persistence`` (e.g. the basepoint of an isolated vertex)."""
    infinite = np.isinf(diagram[:, 1])
    if essential == "drop":
        return diagram[~infinite]
    if essential == "finite":
        diagram = diagram.copy()
        diagram[infinite, 1] = 0.0
        keep = ~infinite | (diagram[:, 1] - diagram[:, 0] > min_persistence)
        return diagram[keep]
    return diagram


def gudhi_diagram(
    edges, distances, essential: str = "inf", min_persistence: float = 0.0
) -> np.ndarray:
    """The H0 diagram GUDHI computes for the lower-star filtration of ``-distances``
    on the vertices with finite distance (and the edges between them).

    ``min_persistence`` is GUDHI's: finite pairs with ``death - birth <=
    min_persistence`` are not reported. Returns sorted pairs.
    """
    d = np.asarray(distances, dtype=np.float64)
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    reach = np.flatnonzero(np.isfinite(d))
    f = -d
    st = gudhi.SimplexTree()
    st.insert_batch(reach[None, :], f[reach])
    inside = np.isfinite(d[edges[:, 0]]) & np.isfinite(d[edges[:, 1]])
    e = edges[inside]
    if e.size:
        st.insert_batch(e.T, np.maximum(f[e[:, 0]], f[e[:, 1]]))
    st.compute_persistence(min_persistence=min_persistence, persistence_dim_max=False)
    diagram = np.asarray(st.persistence_intervals_in_dimension(0), dtype=np.float64).reshape(-1, 2)
    return sort_pairs(_close_essential(diagram, essential, min_persistence))


def union_find_diagram(
    edges, distances, essential: str = "inf", min_persistence: float = 0.0
) -> np.ndarray:
    """The same diagram by a deliberately plain union-find (no rank, no path
    compression, no numpy tricks): add every reachable vertex at ``-d``, then the
    edges by increasing value; when two components meet, the younger (larger
    birth) dies. Meant for small meshes."""
    value = {}
    for v, dv in enumerate(distances):
        if dv != float("inf"):
            value[v] = -float(dv)
    parent = {v: v for v in value}
    birth = dict(value)

    def root(v):
        while parent[v] != v:
            v = parent[v]
        return v

    timed_edges = []
    for i, j in edges:
        i, j = int(i), int(j)
        if i in value and j in value:
            timed_edges.append((max(value[i], value[j]), i, j))
    timed_edges.sort()
    pairs = []
    for t, i, j in timed_edges:
        ri, rj = root(i), root(j)
        if ri == rj:
            continue
        young, old = (ri, rj) if birth[ri] > birth[rj] else (rj, ri)
        if t - birth[young] > min_persistence:
            pairs.append((birth[young], t))
        parent[young] = old
    roots = {root(v) for v in value}
    for r in roots:
        pairs.append((birth[r], float("inf")))
    diagram = np.array(pairs, dtype=np.float64).reshape(-1, 2)
    return sort_pairs(_close_essential(diagram, essential, min_persistence))


def assert_same_diagram(got, expected, atol: float = 1e-9, rtol: float = 0.0, what: str = ""):
    """Equal as multisets of pairs: same size, and sorted pairs equal to ``atol``
    (``inf`` must match ``inf``)."""
    got, expected = sort_pairs(got), sort_pairs(expected)
    label = f" ({what})" if what else ""
    assert got.shape == expected.shape, (
        f"diagram sizes differ{label}: got {got.shape[0]} pairs, expected "
        f"{expected.shape[0]}\n got={got.tolist()}\n expected={expected.tolist()}"
    )
    np.testing.assert_allclose(got, expected, atol=atol, rtol=rtol, err_msg=f"diagram{label}")


def bottleneck_reference(a, b) -> float:
    """Bottleneck distance by its definition, independent of GUDHI and of the
    library's own matching code.

    Points with infinite death are matched among themselves (sorted births;
    inf if their counts differ). Finite points: the smallest candidate cost t
    such that the assignment problem "points of a and diagonal copies of b"
    against "points of b and diagonal copies of a", charging 1 for every pair
    costing more than t, has a zero-cost solution (SciPy's Hungarian solver).
    """
    from scipy.optimize import linear_sum_assignment

    a, b = np.asarray(a, dtype=float).reshape(-1, 2), np.asarray(b, dtype=float).reshape(-1, 2)
    ia, ib = np.isinf(a[:, 1]), np.isinf(b[:, 1])
    if ia.sum() != ib.sum():
        return float("inf")
    essential = float(np.max(np.abs(np.sort(a[ia, 0]) - np.sort(b[ib, 0])), initial=0.0))
    a, b = a[~ia], b[~ib]
    n, m = len(a), len(b)
    if n + m == 0:
        return essential
    big = np.inf
    cost = np.full((n + m, m + n), big)
    for i in range(n):
        for j in range(m):
            cost[i, j] = max(abs(a[i, 0] - b[j, 0]), abs(a[i, 1] - b[j, 1]))
        cost[i, m + i] = (a[i, 1] - a[i, 0]) / 2
    for j in range(m):
        cost[n + j, j] = (b[j, 1] - b[j, 0]) / 2
    cost[n:, m:] = 0.0
    for t in np.unique(cost[np.isfinite(cost)]):  # increasing: the first that works
        over = (cost > t).astype(float)
        rows, cols = linear_sum_assignment(over)
        if over[rows, cols].sum() == 0:
            return max(float(t), essential)
    raise AssertionError("unreachable: the largest candidate always admits a matching")


def weighted_profile(d, w, levels):
    """The definition, by hand: sort the reached distances, accumulate their weights in that
    order, over the total, take the first distance whose share is >= the level (not 0)."""
    keep = np.isfinite(d)
    d, w = d[keep], w[keep]
    order = np.argsort(d, kind="stable")
    d, w = d[order], w[order]
    cdf = np.cumsum(w)
    cdf /= cdf[-1]  # the running total's end: so that the last weighed vertex's share is exactly 1
    out = []
    for q in levels:
        out.append(d[next(i for i in range(len(d)) if cdf[i] != 0 and cdf[i] >= q)])
    return np.append(out, (w * d).sum() / w.sum())


def vertex_areas(vertices, faces) -> np.ndarray:
    """A third of each face's area (half the norm of its edge cross product) to each corner."""
    v = np.asarray(vertices, dtype=np.float64)
    out = np.zeros(len(v))
    for a, b, c in np.asarray(faces):
        area = 0.5 * np.linalg.norm(np.cross(v[b] - v[a], v[c] - v[a]))
        for i in (a, b, c):
            out[i] += area / 3.0
    return out


def vertex_folds(vertices, faces, convex: float) -> np.ndarray:
    """The unsmoothed crease strength, by hand: for each edge with exactly two faces, one minus
    the dot product of their unit normals (the second's flipped when the two run along the edge
    in the same direction), times ``convex`` unless the far corner of the second face lies above
    the first face's plane (with the sign of the enclosed volume); each vertex the mean over its
    edges, weighted by their lengths."""
    v = np.asarray(vertices, dtype=np.float64)
    faces = [tuple(int(i) for i in f) for f in faces]
    volume = sum(float(v[a] @ np.cross(v[b], v[c])) for a, b, c in faces)
    sides: dict = {}
    for f in faces:
        for k in range(3):
            a, b, o = f[k], f[(k + 1) % 3], f[(k + 2) % 3]
            sides.setdefault((min(a, b), max(a, b)), []).append((f, a, o))
    total, weight = np.zeros(len(v)), np.zeros(len(v))
    for (i, j), here in sides.items():
        length = float(np.linalg.norm(v[i] - v[j]))
        fold = 0.0
        if len(here) == 2:
            (f1, a1, _), (f2, a2, o2) = here
            n1 = np.cross(v[f1[1]] - v[f1[0]], v[f1[2]] - v[f1[0]])
            n2 = np.cross(v[f2[1]] - v[f2[0]], v[f2[2]] - v[f2[0]])
            if np.linalg.norm(n1) > 0 and np.linalg.norm(n2) > 0:
                n1, n2 = n1 / np.linalg.norm(n1), n2 / np.linalg.norm(n2)
                if a1 == a2:
                    n2 = -n2
                fold = 1.0 - min(1.0, max(-1.0, float(n1 @ n2)))
                above = float((v[o2] - v[a1]) @ n1) * (1.0 if volume >= 0 else -1.0) > 0
                fold *= 1.0 if above else convex
        for k in (i, j):
            total[k] += fold * length
            weight[k] += length
    return np.divide(total, weight, out=np.zeros(len(v)), where=weight > 0)


def assignment_cost(size, cost, labels_of_regions, counts, penalty):
    """Cost of giving region r the label labels_of_regions[r]: the sum of its costs, plus the
    penalty on the smallest regions of each label beyond its count (the cheapest overflow)."""
    total = cost[np.arange(len(size)), labels_of_regions].sum()
    for c, cap in enumerate(counts):
        sizes = np.sort(size[labels_of_regions == c])
        total += penalty * sizes[: max(0, sizes.size - cap)].sum()
    return total


def near_ties(scores, rtol: float = 1e-9) -> np.ndarray:
    """Rows of ``scores`` whose two largest entries are within ``rtol`` of the largest's
    magnitude (``rtol`` times 1 for a zero row): where the argmax of two floating-point
    computations of the same scores may differ in the last bit."""
    s = np.sort(np.asarray(scores, dtype=np.float64), axis=1)
    if s.shape[1] < 2:
        return np.zeros(len(s), dtype=bool)
    return s[:, -1] - s[:, -2] <= rtol * np.maximum(np.abs(s[:, -1]), 1.0)


def assert_argmax_off_ties(got, scores, rtol: float = 1e-9, max_ties: int = 0, what: str = ""):
    """``got`` (labels of the code under test) is the argmax of the reference ``scores`` on
    every row whose two best scores are apart by more than ``rtol`` (see :func:`near_ties`);
    on the near-tied rows (at most ``max_ties``), ``got`` is one of the near-tied columns.
    Two computations of the same scores in another order agree on the first, not the second."""
    got = np.asarray(got)
    scores = np.asarray(scores, dtype=np.float64)
    tied = near_ties(scores, rtol)
    label = f" ({what})" if what else ""
    assert tied.sum() <= max_ties, f"{int(tied.sum())} rows within {rtol:g} of a tie{label}, at most {max_ties} allowed"
    want = scores.argmax(axis=1)
    bad = np.flatnonzero(~tied & (got != want))
    assert bad.size == 0, f"{bad.size} rows differ from the reference's argmax{label}: rows {bad[:10].tolist()}"
    rows = np.flatnonzero(tied)
    top = scores[rows].max(axis=1)
    chosen = scores[rows, got[rows]]
    assert (chosen >= top - rtol * np.maximum(np.abs(top), 1.0)).all(), f"a near-tied row took a worse column{label}"


def face_patches(vertices, faces, angle: float) -> np.ndarray:
    """The patches between sharp edges, by hand: faces joined across each edge with exactly two
    face sides (sides with a repeated corner skipped) whose faces both have an area and whose
    unit normals (the second's flipped when the two run along the edge in the same direction)
    have a dot product >= cos(angle); a union-find over the faces, each patch numbered in the
    order of its first face."""
    v = np.asarray(vertices, dtype=np.float64)
    faces = [tuple(int(i) for i in f) for f in faces]
    parent = list(range(len(faces)))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    sides: dict = {}
    for k, f in enumerate(faces):
        for j in range(3):
            a, b = f[j], f[(j + 1) % 3]
            if a != b:
                sides.setdefault((min(a, b), max(a, b)), []).append((k, a))
    limit = np.cos(np.radians(angle))
    for here in sides.values():
        if len(here) != 2:
            continue
        (k1, a1), (k2, a2) = here
        f1, f2 = faces[k1], faces[k2]
        n1 = np.cross(v[f1[1]] - v[f1[0]], v[f1[2]] - v[f1[0]])
        n2 = np.cross(v[f2[1]] - v[f2[0]], v[f2[2]] - v[f2[0]])
        if np.linalg.norm(n1) == 0 or np.linalg.norm(n2) == 0:
            continue
        n1, n2 = n1 / np.linalg.norm(n1), n2 / np.linalg.norm(n2)
        if a1 == a2:
            n2 = -n2
        if float(n1 @ n2) >= limit:
            parent[find(k1)] = find(k2)
    roots: dict = {}
    return np.array([roots.setdefault(find(k), len(roots)) for k in range(len(faces))], dtype=np.int64)


def patch_vote_reference(mesh, labels, patch, min_share: float, max_area: float) -> np.ndarray:
    """:func:`geodesic_tda.segmentation.patch_vote` by its definition, patch by patch in a loop,
    given the patches (:func:`face_patches`; face labels from and back to vertices by the
    library's tested conversions)."""
    from geodesic_tda.datasets import face_to_vertex_labels, vertex_to_face_labels

    lab = np.asarray(labels, dtype=np.int64)
    F = mesh.faces
    fl = vertex_to_face_labels(mesh, lab)
    area = mesh.face_areas()
    new = fl.copy()
    moved = np.zeros(len(F), dtype=bool)
    members: dict = {}
    for k, p in enumerate(patch.tolist()):
        members.setdefault(p, []).append(k)
    for mine in members.values():
        total = sum(area[k] for k in mine)
        cover = {}
        for k in mine:
            if fl[k] >= 0:
                cover[int(fl[k])] = cover.get(int(fl[k]), 0.0) + area[k]
        if not cover or not 0 < total <= max_area * area.sum():
            continue
        best = max(sorted(cover), key=lambda c: cover[c])  # ties: the smaller label
        if cover[best] >= min_share * total and any(fl[k] != best for k in mine):
            new[mine] = best
            moved[mine] = True
    out = lab.copy()
    if moved.any():
        corners = np.unique(F[moved])
        out[corners] = face_to_vertex_labels(mesh, new, int(lab.max()) + 1)[corners]
    return out
