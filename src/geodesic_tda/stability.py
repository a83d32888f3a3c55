"""Stability of geodesic persistence diagrams, measured.

The stability theorem for sublevel-set persistence (Cohen-Steiner, Edelsbrunner,
Harer 2007; Chazal et al. 2009) gives, for two functions ``f`` and ``g`` on the
vertices of one graph, ``d_B(D(f), D(g)) <= ||f - g||_inf``. With ``f = -d_x``
this yields two experiments:

* **nearby basepoints**: for vertices ``x`` and ``y`` of one mesh,
  ``d_B(D_x, D_y) <= ||d_x - d_y||_inf <= d(x, y)`` (triangle inequality), see
  :func:`nearby_basepoints`;
* **nearby shapes**: the same basepoint ``x`` on a mesh and on a copy with the
  same faces and moved vertices, ``d_B(D_x, D'_x) <= ||d_x - d'_x||_inf``, see
  :func:`nearby_shapes`; two poses of one procedural body (same triangulation,
  moved by skeletal skinning) are such a pair, see :func:`nearby_poses`.
  (Remeshed copies need a vertex correspondence and are not handled yet.)

Both return a :class:`StabilityReport` saying how tight the bound is (the
distribution of ``d_B / bound``). Their figures are in :mod:`geodesic_tda.plotting`
(:func:`~geodesic_tda.plotting.stability_figure`).

Distances between diagrams (:func:`diagram_distance`): the bottleneck distance of
the finite parts is computed here, exactly, by bipartite matching
(``gudhi.bottleneck_distance`` 3.13 gave wrong values on small diagrams); the
Wasserstein distance is delegated to ``gudhi.wasserstein.wasserstein_distance``.
Essential classes (death ``+inf``) can only be matched with each other: if the
two diagrams have different numbers of them the distance is ``inf``; otherwise
their births are matched in sorted order (optimal on a line), and the bottleneck
distance is the larger of the finite part's distance and the largest birth gap,
the ``q``-Wasserstein distance is ``(W_q(finite)^q + sum gap^q)^(1/q)``.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validation import as_choice, as_diagram, as_positive_int, as_rng, describe

__all__ = [
    "diagram_distance",
    "StabilityReport",
    "basepoint_pairs",
    "nearby_basepoints",
    "nearby_shapes",
    "nearby_poses",
    "perturb_vertices",
    "subdivided_copy",
    "nearby_remesh",
]

_METRICS = ("bottleneck", "wasserstein")
# a diagram distance above its bound by more than this is a bug (the bound is a theorem)
_TOLERANCE = 1e-9


def diagram_distance(
    diagram_1: Any,
    diagram_2: Any,
    metric: str = "bottleneck",
    *,
    order: float = 1.0,
    internal_p: float = np.inf,
) -> float:
    """Bottleneck or Wasserstein distance between two diagrams with essential classes.

    Parameters
    ----------
    diagram_1, diagram_2 : (p, 2) array_like
        Persistence diagrams; deaths may be ``+inf`` (essential classes).
    metric : {"bottleneck", "wasserstein"}
    order : float, default 1.0
        ``q`` of the ``q``-Wasserstein distance (``wasserstein`` only).
    internal_p : float, default inf
        Ground metric ``l_p`` between points (``wasserstein`` only; the
        bottleneck distance always uses ``l_inf``).

    Returns
    -------
    float
        ``inf`` when the numbers of essential classes differ. Finite parts: an
        exact bottleneck distance by bipartite matching (see
        :func:`_bottleneck_finite`), or ``gudhi.wasserstein.wasserstein_distance``; the
        essential classes add their sorted birth gaps (see the module notes).

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.stability import diagram_distance
    >>> a = np.array([[-3.0, np.inf], [-2.0, -1.0]])
    >>> b = np.array([[-3.5, np.inf], [-2.0, -1.2]])
    >>> diagram_distance(a, b)
    0.5
    >>> diagram_distance(a, b[1:])
    inf
    """
    a = as_diagram(diagram_1, "diagram_1")
    b = as_diagram(diagram_2, "diagram_2")
    as_choice(metric, _METRICS, "metric")
    ea, eb = np.isinf(a[:, 1]), np.isinf(b[:, 1])
    if ea.sum() != eb.sum():
        return float("inf")
    gaps = np.abs(np.sort(a[ea, 0]) - np.sort(b[eb, 0]))
    fa, fb = a[~ea], b[~eb]
    if metric == "bottleneck":
        finite = _bottleneck_finite(fa, fb) if (fa.size or fb.size) else 0.0
        return max(finite, float(gaps.max())) if gaps.size else finite
    q = _as_order(order)
    p = _as_internal_p(internal_p)
    from gudhi.wasserstein import wasserstein_distance

    finite = float(wasserstein_distance(fa, fb, order=q, internal_p=p)) if (fa.size or fb.size) else 0.0
    if not gaps.size:
        return finite
    return float((finite**q + np.sum(gaps**q)) ** (1.0 / q))


def _bottleneck_finite(a: np.ndarray, b: np.ndarray) -> float:
    """Exact bottleneck distance between two finite diagrams.

    The smallest candidate cost t (a pairwise L-inf distance or a half
    persistence) for which "points of a + diagonal copies of b" and "points of
    b + diagonal copies of a" have a perfect matching using edges of cost <= t
    (binary search; Hopcroft-Karp from SciPy). Written here because
    ``gudhi.bottleneck_distance`` (3.13) returned wrong values on small
    diagrams, exact mode included (0.524 where brute force gives 0.403, and a
    result that changed with the order of the points).
    """
    import scipy.sparse as sp
    from scipy.sparse.csgraph import maximum_bipartite_matching

    n, m = a.shape[0], b.shape[0]
    cost = np.zeros((n + m, m + n))
    cost[:n, :m] = np.max(np.abs(a[:, None, :] - b[None, :, :]), axis=2)
    cost[:n, m:] = np.inf
    cost[:n, m:][np.arange(n), np.arange(n)] = (a[:, 1] - a[:, 0]) / 2
    cost[n:, :m] = np.inf
    cost[n:, :m][np.arange(m), np.arange(m)] = (b[:, 1] - b[:, 0]) / 2
    candidates = np.unique(cost[np.isfinite(cost)])
    lo, hi = 0, candidates.size - 1
    while lo < hi:
        mid = (lo + hi) // 2
        match = maximum_bipartite_matching(sp.csr_matrix(cost <= candidates[mid]), perm_type="column")
        if np.all(match >= 0):
            hi = mid
        else:
            lo = mid + 1
    return float(candidates[lo])


def _as_order(order: Any) -> float:
    if isinstance(order, bool) or not isinstance(order, numbers.Real) or not (1.0 <= float(order) < np.inf):
        raise ValueError(f"order must be a finite number >= 1, got {order!r}")
    return float(order)


def _as_internal_p(p: Any) -> float:
    if isinstance(p, bool) or not isinstance(p, numbers.Real) or not float(p) >= 1.0:
        raise ValueError(f"internal_p must be a number >= 1 or np.inf, got {p!r}")
    return float(p)


# -- reports ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class StabilityReport:
    """Diagram distances against the stability bound, pair by pair.

    Attributes
    ----------
    kind : str
        ``"basepoints"`` (pairs ``(x, y)`` of one mesh), ``"shapes"`` (the
        same vertex ``x`` on two meshes, so ``pairs[:, 0] == pairs[:, 1]``) or
        ``"remesh"`` (the same vertex on a mesh and its subdivided copy, see
        :func:`nearby_remesh`).
    pairs : ndarray, shape (P, 2), int64
    distance : ndarray, shape (P,)
        ``d_B`` between the two diagrams of each pair.
    bound : ndarray, shape (P,)
        The bound of the experiment: ``d(x, y)`` for basepoints,
        ``||d_x - d'_x||_inf`` for shapes.
    sup_norm : ndarray, shape (P,)
        ``||f - g||_inf`` for the two filtration functions (for basepoints it
        is ``||d_x - d_y||_inf``, between ``distance`` and ``bound``; for shapes
        it equals ``bound``).
    """

    kind: str
    pairs: np.ndarray = field(repr=False)
    distance: np.ndarray = field(repr=False)
    bound: np.ndarray = field(repr=False)
    sup_norm: np.ndarray = field(repr=False)
    metadata: dict = field(default_factory=dict, repr=False)

    @property
    def ratio(self) -> np.ndarray:
        """``distance / bound`` (NaN where the bound is 0)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.bound > 0, self.distance / np.where(self.bound > 0, self.bound, 1.0), np.nan)

    @property
    def excess(self) -> np.ndarray:
        """``distance - bound``: never above ``1e-9`` unless something is wrong."""
        return self.distance - self.bound

    @property
    def n_violations(self) -> int:
        """Pairs where ``distance > bound + 1e-9 * max(1, bound)``."""
        return int(np.count_nonzero(self.excess > _TOLERANCE * np.maximum(1.0, self.bound)))

    def summary(self) -> dict:
        """Counts and ratio quantiles, as plain Python numbers (JSON-ready); the ratios are
        over the pairs with a positive bound (NaN when there is none)."""
        r = self.ratio
        r = r[np.isfinite(r)]
        q = np.quantile(r, [0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0]).tolist() if r.size else [float("nan")] * 7
        positive = self.bound > 0
        s = self.sup_norm[positive] / self.bound[positive]
        return {
            "kind": self.kind,
            "n_pairs": int(self.pairs.shape[0]),
            "n_positive_bound": int(np.count_nonzero(positive)),
            "n_violations": self.n_violations,
            "max_excess": float(self.excess.max()) if self.excess.size else 0.0,
            "ratio_min": q[0],
            "ratio_q10": q[1],
            "ratio_q25": q[2],
            "ratio_median": q[3],
            "ratio_q75": q[4],
            "ratio_q90": q[5],
            "ratio_max": q[6],
            "ratio_mean": float(r.mean()) if r.size else float("nan"),
            "fraction_tight": float(np.mean(r > 0.99)) if r.size else float("nan"),
            "sup_norm_over_bound_median": float(np.median(s)) if s.size else float("nan"),
            "mean_distance": float(self.distance.mean()) if self.distance.size else float("nan"),
            "mean_bound": float(self.bound.mean()) if self.bound.size else float("nan"),
        }

    def to_text(self) -> str:
        """A short, human-readable account of :meth:`summary`.

        Examples
        --------
        >>> import numpy as np
        >>> from geodesic_tda.stability import StabilityReport
        >>> r = StabilityReport("shapes", np.array([[0, 0], [1, 1]]), np.array([0.5, 1.0 + 1e-15]),
        ...                     np.array([1.0, 1.0]), np.array([1.0, 1.0]))
        >>> print(r.to_text())
        stability (shapes): 2 pairs, bound ||d_x - d'_x||_inf
          bound violated: 0 times (largest distance - bound: 1.11e-15, within the floating-point tolerance of 1e-09 x max(1, bound))
          d_B / bound: median 0.750, 10%-90% [0.550, 0.950], max 1.000, tight (> 0.99) for 50.0% of pairs
        """
        s = self.summary()
        what = "d(x, y)" if self.kind == "basepoints" else "||d_x - d'_x||_inf"
        excess = f"largest distance - bound: {s['max_excess']:.3g}"
        if s["n_violations"] == 0 and s["max_excess"] > 0:
            excess += f", within the floating-point tolerance of {_TOLERANCE:g} x max(1, bound)"
        lines = [
            f"stability ({self.kind}): {s['n_pairs']} pairs, bound {what}",
            f"  bound violated: {s['n_violations']} times ({excess})",
        ]
        if s["n_positive_bound"] == 0:
            lines.append("  d_B / bound: undefined, no pair has a positive bound (each pair is one vertex "
                         "twice, or two meshes that agree there)")
            return "\n".join(lines)
        lines.append(
            f"  d_B / bound: median {s['ratio_median']:.3f}, 10%-90% "
            f"[{s['ratio_q10']:.3f}, {s['ratio_q90']:.3f}], max {s['ratio_max']:.3f}, "
            f"tight (> 0.99) for {100 * s['fraction_tight']:.1f}% of pairs"
            + ("" if s["n_positive_bound"] == s["n_pairs"] else
               f" (the {s['n_positive_bound']} pair{'s' if s['n_positive_bound'] != 1 else ''} with a "
               "positive bound)")
        )
        if self.kind == "basepoints":
            lines.append(
                f"  ||d_x - d_y||_inf / d(x, y): median {s['sup_norm_over_bound_median']:.3f}"
            )
        return "\n".join(lines)


def _as_graph(mesh: Any, graph: Any):
    from .persistence import MeshGraph

    if graph is not None:
        if not isinstance(graph, MeshGraph):
            raise TypeError(f"graph must be a MeshGraph, got {type(graph).__name__}")
        return graph
    if isinstance(mesh, MeshGraph):
        return mesh
    return MeshGraph(mesh)


def basepoint_pairs(
    mesh: Any, n_pairs: int = 200, *, at: Any = None, seed: Any = None, graph: Any = None
) -> np.ndarray:
    """Random pairs of vertices: mesh-edge neighbours, or pairs at chosen distances.

    Parameters
    ----------
    mesh : Mesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    n_pairs : int, default 200
    at : sequence of float, optional
        Target geodesic distances. If given, pair ``i`` is a random vertex ``x``
        and the vertex ``y`` whose distance from ``x`` is closest to
        ``at[i % len(at)]``; otherwise, pair ``i`` is a random edge of the mesh
        (distinct edges, at most all of them).
    seed : None, int or numpy Generator
    graph : MeshGraph, optional
        A graph already built for ``mesh``.

    Returns
    -------
    ndarray, shape (P, 2), int64
    """
    g = _as_graph(mesh, graph)
    k = as_positive_int(n_pairs, "n_pairs")
    rng = as_rng(seed, "seed")
    if at is None:
        edges = np.asarray(g.edges, dtype=np.int64)
        if edges.shape[0] == 0:
            raise ValueError("the mesh has no edges to draw neighbour pairs from")
        pick = rng.choice(edges.shape[0], size=min(k, edges.shape[0]), replace=False)
        return edges[np.sort(pick)].copy()
    targets = np.atleast_1d(np.asarray(at, dtype=np.float64))
    if targets.ndim != 1 or targets.size == 0 or not np.isfinite(targets).all() or (targets < 0).any():
        raise ValueError(f"at must be a non-empty sequence of finite distances >= 0, got {at!r}")
    xs = rng.integers(0, g.n_vertices, size=k)
    out = np.empty((k, 2), dtype=np.int64)
    ux, inverse = np.unique(xs, return_inverse=True)
    D = g.distances(ux)
    for i in range(k):
        d = D[inverse[i]]
        out[i] = xs[i], int(np.argmin(np.where(np.isfinite(d), np.abs(d - targets[i % targets.size]), np.inf)))
    return out


def nearby_basepoints(
    mesh: Any,
    pairs: Any = None,
    *,
    n_pairs: int = 200,
    seed: Any = None,
    graph: Any = None,
    essential: str = "inf",
) -> StabilityReport:
    """Bottleneck distance of the diagrams of two basepoints against ``d(x, y)``.

    Parameters
    ----------
    mesh : Mesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    pairs : (P, 2) array_like of int, optional
        The vertex pairs; default ``basepoint_pairs(mesh, n_pairs, seed=seed)``
        (random mesh-edge neighbours).
    n_pairs, seed
        Used only when ``pairs`` is None.
    graph : MeshGraph, optional
    essential : {"inf", "finite", "drop"}
        How the engine reports the basepoint's class (the bound holds for all
        three; ``"inf"`` compares the essential births, i.e. eccentricities).

    Returns
    -------
    StabilityReport
        ``bound = d(x, y)`` (graph distance), ``sup_norm = ||d_x - d_y||_inf``.

    Examples
    --------
    >>> import trimesh
    >>> from geodesic_tda.stability import nearby_basepoints
    >>> rep = nearby_basepoints(trimesh.creation.icosphere(subdivisions=2), n_pairs=20, seed=0)
    >>> rep.n_violations, rep.pairs.shape
    (0, (20, 2))
    """
    g = _as_graph(mesh, graph)
    if pairs is None:
        pairs = basepoint_pairs(g, n_pairs, seed=seed)
    pairs = _as_pairs(pairs, g.n_vertices)
    verts, inverse = np.unique(pairs.ravel(), return_inverse=True)
    inverse = inverse.reshape(-1, 2)
    D = g.distances(verts)
    ds = g.diagrams(verts, essential=essential)
    P = pairs.shape[0]
    dist, bound, sup = np.empty(P), np.empty(P), np.empty(P)
    for i in range(P):
        a, b = inverse[i]
        dist[i] = diagram_distance(ds[a], ds[b])
        bound[i] = D[a, pairs[i, 1]]
        dx, dy = D[a], D[b]
        both = np.isfinite(dx) & np.isfinite(dy)
        sup[i] = float(np.max(np.abs(dx[both] - dy[both]))) if both.any() else 0.0
        if not np.isfinite(bound[i]):
            raise ValueError(f"pair {i} ({pairs[i, 0]}, {pairs[i, 1]}) joins two connected components")
    return StabilityReport("basepoints", pairs, dist, bound, sup, {"essential": essential})


def _as_pairs(pairs: Any, n_vertices: int) -> np.ndarray:
    try:
        arr = np.asarray(pairs)
    except Exception:
        raise TypeError(f"pairs must be a (P, 2) array of vertex indices, got {describe(pairs)}") from None
    if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(f"pairs must be a (P, 2) array of integer vertex indices, got dtype {arr.dtype}")
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] == 0:
        raise ValueError(f"pairs must have shape (P, 2) with P >= 1, got shape {arr.shape}")
    if arr.min() < 0 or arr.max() >= n_vertices:
        raise IndexError(
            f"pairs must hold vertex indices in 0..{n_vertices - 1}, got values from "
            f"{int(arr.min())} to {int(arr.max())}"
        )
    return arr.astype(np.int64)


def nearby_shapes(
    mesh: Any,
    other: Any,
    basepoints: Any = None,
    *,
    n_basepoints: int = 100,
    seed: Any = None,
    essential: str = "inf",
) -> StabilityReport:
    """The same basepoint on two meshes with the same faces: ``d_B`` against
    ``||d_x - d'_x||_inf``.

    Parameters
    ----------
    mesh, other : Mesh, trimesh.Trimesh or (vertices, faces)
        Two embeddings of one triangulation (same vertex count, same faces),
        e.g. ``other = perturb_vertices(mesh, 0.05)``, or a humanoid and the
        same body in another pose (``repose_humanoid``, see
        :func:`nearby_poses`). Vertex ``i`` of one corresponds to vertex ``i``
        of the other.
    basepoints : array_like of int, optional
        Default: ``n_basepoints`` distinct random vertices.
    n_basepoints, seed
        Used only when ``basepoints`` is None.
    essential : {"inf", "finite", "drop"}

    Returns
    -------
    StabilityReport
        ``pairs[:, 0] == pairs[:, 1]`` is the basepoint; ``bound == sup_norm``.

    Examples
    --------
    >>> import trimesh
    >>> from geodesic_tda.stability import nearby_shapes, perturb_vertices
    >>> m = trimesh.creation.icosphere(subdivisions=2)
    >>> rep = nearby_shapes(m, perturb_vertices(m, 0.1, seed=0), n_basepoints=10, seed=0)
    >>> rep.n_violations
    0
    """
    from .mesh import as_mesh

    m1, m2 = as_mesh(mesh), as_mesh(other, name="other")
    if m1.n_vertices != m2.n_vertices or not np.array_equal(m1.faces, m2.faces):
        raise ValueError(
            "mesh and other must share one triangulation (same vertex count and faces), got "
            f"{m1.n_vertices} and {m2.n_vertices} vertices, {m1.n_faces} and {m2.n_faces} faces; "
            "comparing remeshed shapes needs a vertex correspondence, which is not supported yet"
        )
    bp = _sample_basepoints(basepoints, m1.n_vertices, n_basepoints, seed)
    return _same_basepoints("shapes", m1, m2, bp, essential)


def _sample_basepoints(basepoints: Any, n_vertices: int, n_basepoints: int, seed: Any) -> np.ndarray:
    """``basepoints`` checked, or ``n_basepoints`` distinct random vertices, sorted."""
    from ._validation import as_basepoints

    if basepoints is None:
        k = min(as_positive_int(n_basepoints, "n_basepoints"), n_vertices)
        basepoints = np.sort(as_rng(seed, "seed").choice(n_vertices, size=k, replace=False))
    return as_basepoints(basepoints, n_vertices)


def _same_basepoints(kind: str, m1, m2, bp: np.ndarray, essential: str, extend=None) -> StabilityReport:
    """``d_B(D_x, D'_x)`` on two meshes against ``max |d_x - d'_x|``; ``extend``
    maps the first mesh's distances onto the second's vertices (default: the
    same vertices)."""
    from .persistence import MeshGraph

    g1, g2 = MeshGraph(m1), MeshGraph(m2)
    D1, D2 = g1.distances(bp), g2.distances(bp)
    if extend is not None:
        D1 = extend(D1)
    ds1, ds2 = g1.diagrams(bp, essential=essential), g2.diagrams(bp, essential=essential)
    dist = np.array([diagram_distance(ds1[i], ds2[i]) for i in range(bp.size)])
    both = np.isfinite(D1) & np.isfinite(D2)
    sup = np.abs(np.subtract(D1, D2, out=np.zeros_like(D1), where=both)).max(axis=1)
    return StabilityReport(kind, np.column_stack([bp, bp]), dist, sup, sup.copy(), {"essential": essential})


def _distinct_edges(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distinct sorted edges of the faces, and for each face the index of its
    edges ab, bc, ca (shape (3, m))."""
    ab, bc, ca = (np.sort(faces[:, [i, (i + 1) % 3]], axis=1) for i in range(3))
    edges, inverse = np.unique(np.concatenate([ab, bc, ca]), axis=0, return_inverse=True)
    return edges, inverse.reshape(3, -1)


def subdivided_copy(mesh: Any):
    """A remeshed copy of ``mesh``: every triangle split in four at its edge midpoints.

    The original vertices keep their indices ``0..n-1`` and vertex ``n + e``
    is the midpoint of the ``e``-th distinct edge (edges sorted), which is the
    correspondence between the two meshes. The surface is the same, the
    triangulation and its edge graph are not.

    Examples
    --------
    >>> import trimesh
    >>> from geodesic_tda.stability import subdivided_copy
    >>> m = subdivided_copy(trimesh.creation.icosphere(subdivisions=1))
    >>> m.n_vertices, m.n_faces
    (162, 320)
    """
    from .mesh import Mesh, as_mesh

    m = as_mesh(mesh)
    f = m.faces
    edges, edge_of_face = _distinct_edges(f)
    m_ab, m_bc, m_ca = m.n_vertices + edge_of_face
    faces = np.concatenate([
        np.column_stack([f[:, 0], m_ab, m_ca]),
        np.column_stack([f[:, 1], m_bc, m_ab]),
        np.column_stack([f[:, 2], m_ca, m_bc]),
        np.column_stack([m_ab, m_bc, m_ca]),
    ])
    vertices = np.concatenate([m.vertices, 0.5 * (m.vertices[edges[:, 0]] + m.vertices[edges[:, 1]])])
    return Mesh(vertices, faces)


def nearby_remesh(
    mesh: Any,
    basepoints: Any = None,
    *,
    n_basepoints: int = 100,
    seed: Any = None,
    essential: str = "inf",
) -> StabilityReport:
    """The same basepoint on a mesh and on a remeshed copy (:func:`subdivided_copy`),
    compared through the vertex correspondence.

    The original ``-d_x``, extended to the copy linearly (a midpoint takes the
    mean of its edge's ends), has exactly the original H0 diagram on the
    subdivided complex: a midpoint's value lies between its ends, so it creates
    no component, and an inner edge only joins components its triangle's own
    edges have already joined. Both functions then live on one complex and the
    stability theorem applies: ``d_B(D_x, D'_x) <= bound``, where ``bound`` is
    the largest difference between the copy's ``d'_x`` and that extension,
    over all of the copy's vertices.

    Examples
    --------
    >>> import trimesh
    >>> from geodesic_tda.stability import nearby_remesh
    >>> rep = nearby_remesh(trimesh.creation.icosphere(subdivisions=2), n_basepoints=5, seed=0)
    >>> rep.kind, rep.pairs.shape
    ('remesh', (5, 2))
    """
    from .mesh import as_mesh

    m1 = as_mesh(mesh)
    bp = _sample_basepoints(basepoints, m1.n_vertices, n_basepoints, seed)
    edges, _ = _distinct_edges(m1.faces)

    def extend(D: np.ndarray) -> np.ndarray:  # linearly onto the midpoints
        return np.concatenate([D, 0.5 * (D[:, edges[:, 0]] + D[:, edges[:, 1]])], axis=1)

    return _same_basepoints("remesh", m1, subdivided_copy(m1), bp, essential, extend)


def nearby_poses(
    humanoid: Any,
    pose: Any = "walk",
    basepoints: Any = None,
    *,
    n_basepoints: int = 100,
    seed: Any = None,
    essential: str = "inf",
    blend: float = 0.04,
):
    """Two poses of one body: :func:`nearby_shapes` on a humanoid and its reposed copy.

    The copy is :func:`geodesic_tda.datasets.repose_humanoid` of ``humanoid``
    (same vertices and faces, moved by skeletal skinning), so vertex ``x`` of
    one is vertex ``x`` of the other and the stability theorem applies:
    ``d_B(D_x, D'_x) <= ||d_x - d'_x||_inf``. A near-isometric deformation
    keeps the bound, and so the diagrams, close.

    Parameters
    ----------
    humanoid : LabeledMesh
        A mesh from :func:`geodesic_tda.datasets.make_humanoid`.
    pose : str or dict, default "walk"
        The other pose (see :func:`~geodesic_tda.datasets.repose_humanoid`).
    basepoints, n_basepoints, seed, essential
        As in :func:`nearby_shapes` (``seed`` also draws ``pose="random"``).
    blend : float, default 0.04
        Width of the joint blending of the skinning.

    Returns
    -------
    report : StabilityReport
        ``kind == "shapes"``; ``metadata["pose"]`` and ``metadata["reposed_from"]``
        name the two poses.
    other : LabeledMesh
        The reposed humanoid.

    Examples
    --------
    >>> from geodesic_tda.datasets import make_humanoid
    >>> from geodesic_tda.stability import nearby_poses
    >>> h = make_humanoid(1200, seed=0)
    >>> rep, walker = nearby_poses(h, "walk", n_basepoints=5, seed=0)
    >>> rep.n_violations, walker.metadata["pose"]
    (0, 'walk')
    """
    from .datasets import repose_humanoid

    rng = as_rng(seed, "seed")
    other = repose_humanoid(humanoid, pose, seed=rng, blend=blend)
    rep = nearby_shapes(humanoid, other, basepoints, n_basepoints=n_basepoints, seed=rng, essential=essential)
    rep.metadata.update(pose=other.metadata["pose"], reposed_from=other.metadata["reposed_from"])
    return rep, other


def perturb_vertices(mesh: Any, noise: float = 0.05, *, seed: Any = None, smooth: bool = False):
    """A copy of ``mesh`` with moved vertices and the same faces.

    Parameters
    ----------
    mesh : Mesh, trimesh.Trimesh or (vertices, faces)
    noise : float, default 0.05
        Standard deviation of the displacement, in units of the mean edge length.
    seed : None, int or numpy Generator
    smooth : bool, default False
        If False, independent Gaussian noise on every vertex coordinate; if
        True, a smooth deformation (a sum of eight random Gaussian bumps whose
        width is a quarter of the bounding-box diagonal) of the same size.

    Returns
    -------
    Mesh

    Examples
    --------
    >>> import trimesh
    >>> from geodesic_tda.stability import perturb_vertices
    >>> m = trimesh.creation.icosphere(subdivisions=1)
    >>> p = perturb_vertices(m, 0.1, seed=0)
    >>> p.n_vertices == len(m.vertices), bool((p.faces == m.faces).all())
    (True, True)
    """
    from .mesh import Mesh, as_mesh

    m = as_mesh(mesh)
    if isinstance(noise, bool) or not isinstance(noise, numbers.Real) or not (np.isfinite(noise) and noise >= 0):
        raise ValueError(f"noise must be a finite number >= 0, got {noise!r}")
    if not isinstance(smooth, (bool, np.bool_)):
        raise TypeError(f"smooth must be True or False, got {describe(smooth)}")
    rng = as_rng(seed, "seed")
    v, f = m.vertices, m.faces
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    e = e[e[:, 0] != e[:, 1]]
    scale = float(noise) * float(np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1).mean()) if e.size else 0.0
    if not smooth:
        disp = rng.normal(scale=scale, size=v.shape)
    else:
        width = 0.25 * float(np.linalg.norm(v.max(axis=0) - v.min(axis=0))) or 1.0
        centres = v[rng.integers(0, v.shape[0], size=8)]
        amps = rng.normal(size=(8, 3))
        w = np.exp(-np.sum((v[:, None, :] - centres[None]) ** 2, axis=2) / (2 * width**2))
        disp = w @ amps
        rms = float(np.sqrt(np.mean(disp**2))) or 1.0
        disp *= scale / rms
    return Mesh(v + disp, f, name=m.name)
