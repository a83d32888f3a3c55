"""Segment meshes into parts from the topological signatures of their vertices.

The signature of a vertex ``x`` is the H0 persistence diagram of ``-d_x``
(:meth:`~geodesic_tda.MeshGraph.diagrams`). :class:`VertexSegmenter` learns the
part label of a vertex from its vectorized signature (Carriere, Oudot and
Ovsjanikov, SGP 2015): signatures of a random sample of the labelled vertices
of the training meshes, a vectorizer, a classifier, a smoothing of the
predicted probabilities over the edge graph of the mesh to predict, and the
removal of the small islands of the predicted labels (:func:`remove_islands`).

Scale normalization
-------------------
Meshes of one category come at different scales, so cross-mesh work divides
every diagram by a scale of its mesh (:func:`mesh_scale`); dividing the pairs
is the same as scaling the mesh, since ``d_x`` scales linearly:

* ``"diameter"`` (the default): the geodesic diameter (estimated by repeated farthest-point
  sweeps from vertex 0, a lower bound);
* ``"area"``: ``sqrt(surface area)``;
* ``"none"``: the raw distances.

On the Labeled PSB leave-one-mesh-out benchmark (Human, 1500 training vertices
per mesh, extra trees) ``"diameter"`` gave 0.891 mean per-vertex accuracy and
``"area"`` 0.870, and both the same on Ant (0.962 / 0.963); the diameter is an
intrinsic length like the signature itself, while the area also measures
the thickness of limbs. Hence the default; the grid of
``benchmarks/results/bench_segmentation.md`` has the other categories.

Examples
--------
>>> import geodesic_tda as gt
>>> from geodesic_tda.datasets import make_humanoid_dataset
>>> from geodesic_tda.segmentation import VertexSegmenter
>>> train = make_humanoid_dataset(2, n_vertices=1000, seed=1)
>>> test = make_humanoid_dataset(3, n_vertices=1000, seed=1)[2]
>>> from sklearn.ensemble import ExtraTreesClassifier
>>> seg = VertexSegmenter(classifier=ExtraTreesClassifier(50, random_state=0),
...                       train_size=300, random_state=0).fit(train)
>>> pred = seg.predict(test)
>>> pred.shape == (test.n_vertices,)
True
>>> bool((pred == test.vertex_labels).mean() > 0.6)
True
"""

from __future__ import annotations

import numbers
import warnings
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
from sklearn.base import BaseEstimator, ClassifierMixin, TransformerMixin, clone
from sklearn.ensemble import ExtraTreesClassifier
from sklearn.pipeline import FeatureUnion, make_pipeline
from sklearn.utils.validation import check_is_fitted, has_fit_parameter

from ._validation import as_choice, as_n_threads, as_scale
from ._validation import describe as _describe
from .branches import BRANCH_NAMES, branch_features, branch_layout, branch_of
from .datasets import LabeledMesh
from .diagrams import DiagramSet
from .mesh import Mesh, as_mesh
from .persistence import MeshGraph
from .shape import frame_features, local_shape_features
from .vectorize import DiagramSelector, Landscape

__all__ = [
    "NORMALIZATIONS",
    "SMOOTHINGS",
    "mesh_scale",
    "signatures",
    "PersistentPoints",
    "default_vectorizer",
    "smooth_probabilities",
    "crease_strength",
    "remove_islands",
    "face_vote",
    "assign_branches",
    "attach_branch_parts",
    "branch_counts",
    "branch_layout_model",
    "neighbourhood_features",
    "heat_features",
    "cotangent_laplacian",
    "VertexSegmenter",
]

NORMALIZATIONS = ("diameter", "area", "none")
#: ``assign_branches`` acts when the training meshes' branches are at least this pure.
BRANCH_PURITY = 0.95
#: In the layout term of ``assign_branches``, two branches whose labels were never seen
#: together cost as much as a pair lying this many standard deviations off.
UNSEEN_PAIR_Z = 3.0
SMOOTHINGS = ("vote", "crf", "none")




def _as_graph(mesh: Any) -> MeshGraph:
    return mesh if isinstance(mesh, MeshGraph) else MeshGraph(as_mesh(mesh))


# ---------------------------------------------------------------------------------------------
# scale normalization and signatures
# ---------------------------------------------------------------------------------------------
def _diameter(graph: MeshGraph, sweeps: int = 3) -> float:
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
    >>> from geodesic_tda.segmentation import mesh_scale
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
        scale = _diameter(_as_graph(mesh))
    if not np.isfinite(scale) or scale <= 0:
        raise ValueError(
            f"cannot normalize by {normalize!r}: the mesh's {normalize} is {scale} "
            "(a degenerate mesh); use normalize='none'"
        )
    return float(scale)


def signatures(mesh: Any, basepoints: Any = None, *, normalize: str = "diameter",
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
    >>> from geodesic_tda.segmentation import signatures
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    >>> f = [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]
    >>> a = signatures((v, f), [0], normalize="none")[0]
    >>> b = signatures((10 * v, f), [0], normalize="area")[0]
    >>> bool(np.allclose(b * np.sqrt(1.5 + np.sqrt(3) / 2), a))
    True
    """
    graph = _as_graph(mesh)
    return _normalized(graph.diagrams(basepoints, **diagram_options), mesh_scale(graph, normalize), normalize)


def _normalized(ds: DiagramSet, scale: float, normalize: str) -> DiagramSet:
    """Raw diagrams ``ds`` divided by ``scale``, the metadata recording ``normalize`` and ``scale``."""
    return DiagramSet(ds.pairs / scale, ds.offsets, ds.basepoints, dict(ds.metadata, normalize=normalize, scale=scale))


# ---------------------------------------------------------------------------------------------
# the sorted-points vectorization
# ---------------------------------------------------------------------------------------------
def _diagram_rank(index: np.ndarray, key: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Order of points by (diagram, key decreasing) and each point's rank in its diagram."""
    order = np.lexsort((-key, index))
    idx = index[order]
    starts = np.searchsorted(idx, np.arange(k))
    return order, np.arange(idx.size) - starts[idx]


class PersistentPoints(BaseEstimator, TransformerMixin):
    """The most persistent points of each diagram, as a fixed-length vector.

    For each diagram: the births of its essential points (``death = inf``;
    ``n_essential`` of them, by increasing birth, zero padded), then the
    ``n_points`` finite points of largest persistence, by decreasing
    persistence, each as ``(birth, death)``, padded with ``(0, 0)``. For the
    geodesic signature ``f = -d_x`` the first value is minus the geodesic
    eccentricity of the basepoint and each finite point is minus the distance
    to an extremity of the shape and minus the distance to where its branch
    joins the rest, a direct reading of the diagram that tree ensembles use
    well. ``(0, 0)`` is a point on the diagonal at the basepoint's value, the
    natural "no point". With ``relative=True`` the same values divided by the
    first essential birth are appended (scale-free per diagram).

    Parameters
    ----------
    n_points : int, default 10
    n_essential : int, default 1
        Essential births to keep (0 for none).
    relative : bool, default False

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.vectorize import DiagramSelector
    >>> from geodesic_tda.segmentation import PersistentPoints
    >>> d = np.array([[-4.0, np.inf], [-3.0, -2.5], [-3.5, -1.0]])
    >>> PersistentPoints(n_points=3).fit_transform([d])
    array([[-4. , -3.5, -1. , -3. , -2.5,  0. ,  0. ]])
    """

    def __init__(self, n_points=10, n_essential=1, relative=False):
        self.n_points = n_points
        self.n_essential = n_essential
        self.relative = relative

    def _check(self):
        for name, low in (("n_points", 1), ("n_essential", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Integral) or v < low:
                raise ValueError(f"PersistentPoints: {name} must be an int >= {low}, got {v!r}")
        if not isinstance(self.relative, (bool, np.bool_)):
            raise TypeError(f"PersistentPoints: relative must be True or False, got {self.relative!r}")

    def fit(self, X, y=None):
        """Check the parameters; nothing is learned."""
        self._check()
        _flat(X)
        return self

    def transform(self, X):
        """``(n_diagrams, n_essential + 2 * n_points)`` array (twice that with ``relative``)."""
        self._check()
        pairs, offsets = _flat(X)
        k = offsets.size - 1
        E, K = int(self.n_essential), int(self.n_points)
        index = np.repeat(np.arange(k), np.diff(offsets))
        ess = ~np.isfinite(pairs[:, 1])
        out_e = np.zeros((k, E))
        if E and ess.any():
            order, rank = _diagram_rank(index[ess], -pairs[ess, 0], k)
            keep = rank < E
            out_e[index[ess][order][keep], rank[keep]] = pairs[ess, 0][order][keep]
        fin = ~ess
        out_p = np.zeros((k, K, 2))
        if fin.any():
            p = pairs[fin]
            order, rank = _diagram_rank(index[fin], p[:, 1] - p[:, 0], k)
            keep = rank < K
            out_p[index[fin][order][keep], rank[keep]] = p[order][keep]
        out = np.hstack([out_e, out_p.reshape(k, 2 * K)])
        if self.relative:
            ref = np.where(out_e[:, :1] != 0, np.abs(out_e[:, :1]), 1.0) if E else np.ones((k, 1))
            out = np.hstack([out, out / ref])
        return out


def _flat(X) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(X, DiagramSet):
        return X.pairs, X.offsets
    if isinstance(X, (str, bytes)) or not hasattr(X, "__len__"):
        raise TypeError(f"expected a DiagramSet or a list of (m, 2) arrays, got {_describe(X)}")
    return (lambda ds: (ds.pairs, ds.offsets))(DiagramSet.from_list(list(X)))


def default_vectorizer() -> FeatureUnion:
    """The vectorizer :class:`VertexSegmenter` uses by default.

    The union of :class:`PersistentPoints` (``n_points=10``: the eccentricity
    and the ten most persistent points) and the first 5 persistence
    landscapes at resolution 50 of the finite points
    (``DiagramSelector(use=True)`` then :class:`~geodesic_tda.vectorize.Landscape`),
    the best combination of the benchmark's grid.
    """
    return FeatureUnion([
        ("points", PersistentPoints(n_points=10)),
        ("landscape", make_pipeline(DiagramSelector(use=True), Landscape(num_landscapes=5, resolution=50))),
    ])


# ---------------------------------------------------------------------------------------------
# smoothing over the mesh
# ---------------------------------------------------------------------------------------------
def _walk_matrix(graph: MeshGraph, factor: np.ndarray | None = None) -> sp.csr_matrix:
    """Row-stochastic neighbour averaging, edge weights 1 / length (times ``factor`` per edge)."""
    e, w = graph.edges, graph.edge_lengths
    n = graph.n_vertices
    positive = w[w > 0]
    floor = positive.min() if positive.size else 1.0
    inv = 1.0 / np.maximum(w, floor)
    if factor is not None:
        inv = inv * factor
    W = sp.csr_matrix((np.concatenate([inv, inv]), (np.concatenate([e[:, 0], e[:, 1]]),
                                                    np.concatenate([e[:, 1], e[:, 0]]))), shape=(n, n))
    deg = np.asarray(W.sum(axis=1)).ravel()
    deg[deg == 0] = 1.0
    return sp.diags(1.0 / deg) @ W


def _as_proba(proba: Any, n_vertices: int, min_classes: int = 0) -> np.ndarray:
    """``proba`` as float64, one row per vertex (and at least ``min_classes`` columns)."""
    P = np.asarray(proba, dtype=np.float64)
    if P.ndim != 2 or P.shape[0] != n_vertices or P.shape[1] < min_classes:
        raise ValueError(f"proba must have shape (n_vertices, n_classes) = ({n_vertices}, c), got {P.shape}")
    return P


def crease_strength(mesh: Any, *, radius: float = 0.005, convex: float = 0.2,
                    scale: float | None = None) -> np.ndarray:
    """How sharply the surface folds around each vertex, concave folds first.

    Each interior edge between two faces with unit normals ``n1``, ``n2``
    counts ``1 - n1 . n2`` (0 on a flat edge, 2 on a folded-back one), times
    ``convex`` where the fold is convex (the far corner of one face lies
    below the other face's plane, outward normals by the sign of the enclosed
    volume); each vertex takes the length-weighted mean over its edges, and
    the values are averaged by heat diffusion over ``radius`` (in units of
    ``scale``, default the geodesic diameter; :func:`heat_features`), so a
    crease is a band a few edges wide on any triangulation. Parts of a shape
    tend to meet along concave creases (the minima rule: Hoffman and
    Richards 1984; Katz and Tal's angular distance 2003 also discounts convex
    edges). A pair of faces wound inconsistently is read as if they were
    consistent; a boundary or non-manifold edge, and a degenerate face,
    count 0.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    radius : float, default 0.005
        In ``(0, 1)``; the heat radius (:func:`heat_features`).
    convex : float, default 0.2
        Weight of convex folds against concave ones, in ``[0, 1]``.
    scale : float, optional
        Default :func:`mesh_scale` (the geodesic diameter).

    Returns
    -------
    ndarray, shape (n_vertices,)
        ``>= 0``.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.segmentation import crease_strength
    >>> v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [2, 0, 1], [2, 1, 1]]
    >>> f = [[0, 1, 2], [1, 3, 2], [1, 4, 3], [4, 5, 3]]   # a flat square, then a fold up
    >>> c = crease_strength((v, f), radius=0.01)
    >>> bool(c[[1, 3]].min() > 10 * c[[0, 2, 4, 5]].max())   # on the fold, not beside it
    True
    """
    graph = _as_graph(mesh)
    if isinstance(convex, bool) or not isinstance(convex, numbers.Real) or not 0 <= convex <= 1:
        raise ValueError(f"convex must be a number in [0, 1], got {_describe(convex)}")
    if isinstance(radius, bool) or not isinstance(radius, numbers.Real) or not 0 < radius < 1:
        raise ValueError(f"radius must be a number in (0, 1) (a fraction of the scale), got {_describe(radius)}")
    scale = as_scale(scale)
    n, m = graph.n_vertices, graph.mesh
    E = graph.edges
    V, F = m.vertices, m.faces
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    norm = np.linalg.norm(N, axis=1)
    N = N / np.where(norm > 0, norm, 1.0)[:, None]
    # every side of every face, with the edge it lies on
    A, B, far = F.ravel(), F[:, [1, 2, 0]].ravel(), F[:, [2, 0, 1]].ravel()
    face = np.repeat(np.arange(len(F)), 3)
    real = A != B  # a face with a repeated corner has a side that is no edge
    A, B, far, face = A[real], B[real], far[real], face[real]
    ekey = np.minimum(E[:, 0], E[:, 1]) * n + np.maximum(E[:, 0], E[:, 1])
    order = np.argsort(ekey)
    side = order[np.searchsorted(ekey[order], np.minimum(A, B) * n + np.maximum(A, B))]
    s = np.argsort(side, kind="stable")
    count = np.bincount(side, minlength=len(E))
    first = s[np.r_[True, side[s][1:] != side[s][:-1]]]
    first = first[count[side[first]] == 2]  # manifold interior edges: two sides in a row
    second = s[np.searchsorted(side[s], side[first]) + 1]
    f1, f2 = face[first], face[second]
    n2 = np.where((A[first] == A[second])[:, None], -N[f2], N[f2])  # same direction: wound apart
    fold = 1.0 - np.clip((N[f1] * n2).sum(axis=1), -1.0, 1.0)
    height = ((V[far[second]] - V[A[first]]) * N[f1]).sum(axis=1)
    volume = np.einsum("ij,ij->", V[F[:, 0]], np.cross(V[F[:, 1]], V[F[:, 2]]))
    concave = height * (1.0 if volume >= 0 else -1.0) > 0
    fold = np.where(concave, 1.0, float(convex)) * fold
    fold[(norm[f1] == 0) | (norm[f2] == 0)] = 0.0
    d = np.zeros(len(E))
    d[side[first]] = fold
    length = graph.edge_lengths
    total = np.bincount(E.ravel(), np.repeat(d * length, 2), n)
    weight = np.bincount(E.ravel(), np.repeat(length, 2), n)
    c = total / np.where(weight > 0, weight, 1.0)
    return np.maximum(_heat_operator(graph, (float(radius),), scale)(c[:, None])[:, 1], 0.0)


def _crease_factor(graph: MeshGraph, crease: float) -> np.ndarray | None:
    """Per edge ``exp(-crease * c / mean c)``, ``c`` the mean :func:`crease_strength` of its ends."""
    if crease == 0:
        return None
    c = crease_strength(graph)
    ce = 0.5 * (c[graph.edges[:, 0]] + c[graph.edges[:, 1]])
    positive = ce[ce > 0]
    if not positive.size:
        return None
    return np.exp(-float(crease) * ce / positive.mean())


def smooth_probabilities(mesh: Any, proba: Any, *, method: str = "vote", n_iter: int = 20,
                         strength: float = 0.9, crease: float = 0.0) -> np.ndarray:
    """Smooth per-vertex class probabilities over the edge graph of ``mesh``.

    ``"vote"``: iterated neighbourhood voting, ``Q <- (1 - s) P + s W Q``
    ``n_iter`` times from ``Q = P`` (``W`` averages the neighbours of a vertex
    with weights ``1 / edge length``; ``s = strength``). It is the
    fixed-point iteration of label spreading: as ``n_iter`` grows, ``Q``
    minimises ``(1 - s) |Q - P|^2 + s`` times the weighted disagreement
    between neighbours.

    ``"crf"``: mean-field inference of a Potts conditional random field whose
    unary term is ``-log P`` and whose pairwise term costs ``strength`` per
    unit of (normalized) edge weight between differently labelled
    neighbours: ``Q <- softmax(log P + strength * n_neighbours * W Q)``.

    With ``crease > 0`` each edge's weight in ``W`` is multiplied by
    ``exp(-crease * c / mean c)``, ``c`` the mean :func:`crease_strength` of
    its ends (the mean over the edges with ``c > 0``): less is averaged
    across concave creases, where parts tend to meet, so a predicted
    boundary moves to the crease near it.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    proba : array_like, shape (n_vertices, n_classes)
    method : {"vote", "crf", "none"}
    n_iter : int, default 20
    strength : float, default 0.9
        In ``[0, 1)`` for ``"vote"``; ``>= 0`` for ``"crf"``.
    crease : float, default 0.0
        ``>= 0``; 0 weighs the edges by length only.

    Returns
    -------
    ndarray, shape (n_vertices, n_classes)
        Rows sum to 1.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.segmentation import smooth_probabilities
    >>> strip = ([[i, j, 0] for i in range(5) for j in range(2)],
    ...          [[2 * i, 2 * i + 2, 2 * i + 1] for i in range(4)]
    ...          + [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(4)])
    >>> P = np.tile([[0.9, 0.1]], (10, 1)); P[4] = [0.2, 0.8]   # one outlier
    >>> smooth_probabilities(strip, P).argmax(axis=1).tolist()
    [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    """
    method = as_choice(method, SMOOTHINGS, "method")
    graph = _as_graph(mesh)
    P = _as_proba(proba, graph.n_vertices)
    if isinstance(n_iter, bool) or not isinstance(n_iter, numbers.Integral) or n_iter < 0:
        raise ValueError(f"n_iter must be an int >= 0, got {n_iter!r}")
    if isinstance(strength, bool) or not isinstance(strength, numbers.Real) or not np.isfinite(strength):
        raise TypeError(f"strength must be a number, got {_describe(strength)}")
    if method == "vote" and not 0 <= strength < 1:
        raise ValueError(f"strength must be in [0, 1) for method='vote', got {strength}")
    if method == "crf" and strength < 0:
        raise ValueError(f"strength must be >= 0 for method='crf', got {strength}")
    if isinstance(crease, bool) or not isinstance(crease, numbers.Real) or not (np.isfinite(crease) and crease >= 0):
        raise ValueError(f"crease must be a finite number >= 0, got {_describe(crease)}")
    if method == "none" or n_iter == 0 or strength == 0:
        return P / np.maximum(P.sum(axis=1, keepdims=True), 1e-300)
    W = _walk_matrix(graph, _crease_factor(graph, crease))
    if method == "vote":
        Q = P.copy()
        for _ in range(int(n_iter)):
            Q = (1.0 - strength) * P + strength * (W @ Q)
    else:
        logP = np.log(np.maximum(P, 1e-6))
        degree = np.diff(W.indptr).astype(np.float64)[:, None]
        Q = P
        for _ in range(int(n_iter)):
            Z = logP + strength * degree * (W @ Q)
            Z -= Z.max(axis=1, keepdims=True)
            Q = np.exp(Z)
            Q /= Q.sum(axis=1, keepdims=True)
    return Q / np.maximum(Q.sum(axis=1, keepdims=True), 1e-300)


def face_vote(mesh: Any, proba: Any) -> np.ndarray:
    """Vertex labels the way per-face ground truth gives them: through the faces.

    Each face takes the argmax of the mean of its three corners'
    probabilities, then each vertex the label of the area-weighted majority
    of its incident faces (:func:`~geodesic_tda.datasets.face_to_vertex_labels`,
    the rule that turns a per-face labelling such as the Labeled PSB's into
    per-vertex labels). Only vertices on a predicted boundary can change: a
    vertex on the border of two parts takes the part that covers most of the
    area around it, as its true label does, where the argmax of its own
    probabilities is a near coin toss. A vertex that no face touches keeps
    its argmax.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    proba : array_like, shape (n_vertices, n_classes)

    Returns
    -------
    ndarray of int64, shape (n_vertices,)
        Indices into the columns of ``proba``.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.segmentation import face_vote
    >>> v = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [4, 1, 0]]
    >>> f = [[0, 1, 3], [1, 4, 3], [1, 2, 4], [2, 5, 4]]    # the last face is large
    >>> P = np.array([[.9, .1], [.4, .6], [.1, .9], [.9, .1], [.6, .4], [.1, .9]])
    >>> P.argmax(axis=1).tolist(), face_vote((v, f), P).tolist()
    ([0, 1, 1, 0, 0, 1], [0, 0, 1, 0, 1, 1])
    """
    from .datasets import face_to_vertex_labels

    m = _as_graph(mesh).mesh
    P = _as_proba(proba, m.n_vertices, min_classes=1)
    own = P.argmax(axis=1).astype(np.int64)
    if m.n_faces == 0:
        return own
    faces = P[m.faces].mean(axis=1).argmax(axis=1)
    out = face_to_vertex_labels(m, faces, P.shape[1])
    return np.where(out >= 0, out, own)


def _label_components(edges: np.ndarray, labels: np.ndarray) -> tuple[int, np.ndarray]:
    """Connected components of the subgraph of the edges whose ends share a label."""
    n = labels.size
    same = edges[labels[edges[:, 0]] == labels[edges[:, 1]]]
    A = sp.csr_matrix((np.ones(len(same)), (same[:, 0], same[:, 1])), shape=(n, n))
    return connected_components(A, directed=False)


def _region_votes(edges, lab, comp, n_comp, movable, into, n_labels):
    """For each region (``comp``: each vertex's, of ``n_comp``) that is ``movable``, the label
    most of its edges into regions marked ``into`` lead to (ties: the smaller label); -1 for
    a region that does not move or has no such edge."""
    a = np.concatenate([edges[:, 0], edges[:, 1]])
    b = np.concatenate([edges[:, 1], edges[:, 0]])
    cross = (comp[a] != comp[b]) & movable[comp[a]] & into[comp[b]]
    votes = sp.csr_matrix((np.ones(int(cross.sum())), (comp[a[cross]], lab[b[cross]])),
                          shape=(n_comp, n_labels)).toarray()
    return np.where(votes.sum(axis=1) > 0, votes.argmax(axis=1), -1)


def remove_islands(mesh: Any, labels: Any, min_size: float = 0.01, max_rounds: int = 10) -> np.ndarray:
    """Relabel the small islands of a vertex labelling with the label around them.

    An island is a connected component (over the edge graph of ``mesh``) of
    vertices sharing one label. Every island of fewer than ``min_size *
    n_vertices`` vertices next to a large island takes the label most of
    its edges to large islands lead to (all small islands at once); this is
    repeated, so clusters of small islands are absorbed from outside, until
    no small island touches a large one, or ``max_rounds`` times. A small
    island that is a whole connected component of the mesh, or lies among
    small islands only, is kept.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    labels : array_like of int, shape (n_vertices,)
    min_size : float, default 0.01
        Fraction of the vertex count, in ``[0, 1)``; 0 changes nothing.
    max_rounds : int, default 10

    Returns
    -------
    ndarray of int64, shape (n_vertices,)

    Examples
    --------
    >>> from geodesic_tda.segmentation import remove_islands
    >>> strip = ([[i, j, 0] for i in range(5) for j in range(2)],
    ...          [[2 * i, 2 * i + 2, 2 * i + 1] for i in range(4)]
    ...          + [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(4)])
    >>> remove_islands(strip, [0, 0, 0, 0, 1, 0, 0, 0, 0, 0], min_size=0.2).tolist()
    [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    """
    graph = _as_graph(mesh)
    n = graph.n_vertices
    lab = np.asarray(labels)
    if lab.dtype == np.bool_ or not np.issubdtype(lab.dtype, np.integer):
        raise TypeError(f"labels must be integer vertex labels, got {_describe(lab)}")
    if lab.shape != (n,):
        raise ValueError(f"labels must have one label per vertex, shape ({n},), got shape {lab.shape}")
    if isinstance(min_size, bool) or not isinstance(min_size, numbers.Real) or not 0 <= min_size < 1:
        raise ValueError(f"min_size must be a fraction of the vertex count in [0, 1), got {min_size!r}")
    if isinstance(max_rounds, bool) or not isinstance(max_rounds, numbers.Integral) or max_rounds < 0:
        raise ValueError(f"max_rounds must be an int >= 0, got {max_rounds!r}")
    lab = lab.astype(np.int64)
    edges = graph.edges
    if min_size == 0 or n == 0 or edges.size == 0:
        return lab
    values, lab = np.unique(lab, return_inverse=True)  # labels 0..c-1 while voting
    lab = lab.reshape(n)
    for _ in range(int(max_rounds)):
        n_comp, comp = _label_components(edges, lab)
        small = np.bincount(comp, minlength=n_comp) < min_size * n
        new = _region_votes(edges, lab, comp, n_comp, small, ~small, values.size)
        if not (new >= 0).any():
            break
        move = new[comp] >= 0
        lab[move] = new[comp[move]]
    return values[lab]


def _as_class_labels(labels, n_vertices, n_classes):
    """``labels`` as int64, one per vertex, in ``[-1, n_classes)``."""
    lab = np.asarray(labels, dtype=np.int64)
    if lab.shape != (n_vertices,):
        raise ValueError(f"labels must have one label per vertex, shape ({n_vertices},), got shape {lab.shape}")
    if lab.size and (lab.min() < -1 or lab.max() >= n_classes):
        raise ValueError(f"labels must lie in [-1, {n_classes}), got values in [{lab.min()}, {lab.max()}]")
    return lab


def region_counts(mesh: Any, labels: Any, n_classes: int, min_size: float = 0.01) -> np.ndarray:
    """How many regions each label forms: connected components (over the edge
    graph of ``mesh``) of vertices sharing a label, of at least ``min_size *
    n_vertices`` vertices. Labels are ``0 .. n_classes - 1``; ``-1`` (unlabelled)
    is not counted.

    Examples
    --------
    >>> from geodesic_tda.segmentation import region_counts
    >>> strip = ([[i, j, 0] for i in range(5) for j in range(2)],
    ...          [[2 * i, 2 * i + 2, 2 * i + 1] for i in range(4)]
    ...          + [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(4)])
    >>> region_counts(strip, [0, 0, 1, 1, 0, 0, 1, 1, 0, 0], 2).tolist()
    [3, 2]
    """
    graph = _as_graph(mesh)
    lab = _as_class_labels(labels, graph.n_vertices, n_classes)
    n_comp, comp = _label_components(graph.edges, lab)
    size = np.bincount(comp, minlength=n_comp)
    label_of = np.empty(n_comp, dtype=np.int64)
    label_of[comp] = lab
    keep = (size >= min_size * lab.size) & (label_of >= 0)
    return np.bincount(label_of[keep], minlength=n_classes)


def assign_regions(mesh: Any, proba: Any, counts: Any, *, penalty: float = 2.0) -> np.ndarray:
    """Relabel the regions of the argmax labelling so that each part keeps the
    number of regions it should have.

    The regions (connected components of vertices sharing the argmax label
    of ``proba``) get one label each by a minimum-cost assignment (Hungarian
    method): giving label ``c`` to region ``r`` costs ``-sum log proba[v, c]``
    over its vertices; label ``c`` takes ``counts[c]`` regions at that cost,
    any further ones at ``penalty`` more per vertex. So two fingers predicted
    as the same finger, where the training hands had that finger once, are
    split between it and the likeliest part left over.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    proba : array_like, shape (n_vertices, n_classes)
    counts : array_like of int, shape (n_classes,)
        Regions per label (:func:`region_counts` on training meshes).
    penalty : float, default 2.0
        Nats per vertex for a region beyond its label's count.

    Returns
    -------
    ndarray of int64, shape (n_vertices,)
        A label (column of ``proba``) per vertex.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.segmentation import assign_regions
    >>> strip = ([[i, j, 0] for i in range(5) for j in range(2)],
    ...          [[2 * i, 2 * i + 2, 2 * i + 1] for i in range(4)]
    ...          + [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(4)])
    >>> P = np.array([[0.9, 0.1]] * 4 + [[0.2, 0.8]] * 2 + [[0.6, 0.4]] * 4)
    >>> assign_regions(strip, P, [1, 1]).tolist()  # two label-0 ends, 0 allowed once
    [0, 0, 0, 0, 1, 1, 1, 1, 1, 1]
    """
    graph = _as_graph(mesh)
    P = _as_proba(proba, graph.n_vertices)
    cap = _check_counts(P, counts, penalty)
    lab = P.argmax(axis=1)
    if lab.size == 0:
        return lab.astype(np.int64)
    n_comp, comp = _label_components(graph.edges, lab)
    return _assign_groups(P, comp, n_comp, cap, penalty)[comp]


def _check_counts(P, counts, penalty):
    cap = np.asarray(counts)
    if cap.shape != (P.shape[1],) or not np.issubdtype(cap.dtype, np.integer) or (cap < 0).any():
        raise ValueError(f"counts must be {P.shape[1]} ints >= 0 (regions per label), got {_describe(cap)}")
    if isinstance(penalty, bool) or not isinstance(penalty, numbers.Real) or not penalty >= 0:
        raise ValueError(f"penalty must be a number >= 0, got {penalty!r}")
    return cap


def _assign_groups(P, group, n_groups, cap, penalty):
    """A label for each group ``0..n_groups-1`` of vertices (``group``: each vertex's, -1 for
    none), by the min-cost assignment of :func:`assign_regions`: label ``c`` to group ``g``
    costs ``-sum log P[v, c]`` over its vertices; ``cap[c]`` groups per label at that cost,
    more at ``penalty`` per vertex."""
    return _assign_groups_from_cost(*_group_costs(P, group, n_groups), cap, penalty)


def _group_costs(P, group, n_groups):
    """``(cost, size)``: each group's ``-sum log P`` per label and its vertex count."""
    inside = group >= 0
    cost = np.zeros((n_groups, P.shape[1]))
    np.add.at(cost, group[inside], -np.log(np.maximum(P[inside], 1e-12)))
    return cost, np.bincount(group[inside], minlength=n_groups).astype(np.float64)


def _assign_groups_from_cost(cost, size, cap, penalty):
    """:func:`_assign_groups` from each group's cost per label and size."""
    from scipy.optimize import linear_sum_assignment

    n_groups, n_labels = cost.shape
    # columns: each label's counted slots, then n_groups overflow slots each (enough for any assignment)
    slots = np.concatenate([np.repeat(np.arange(n_labels), cap),
                            np.repeat(np.arange(n_labels), n_groups)])
    extra = np.concatenate([np.zeros(int(cap.sum())), np.ones(n_labels * n_groups)])
    matrix = cost[:, slots] + penalty * size[:, None] * extra[None, :]
    rows, cols = linear_sum_assignment(matrix)
    new = np.empty(n_groups, dtype=np.int64)
    new[rows] = slots[cols]
    return new


def _branch_summary(graph, lab, n_classes, persistence):
    """(branch labelling, its base distances, each branch's majority class or -1, purity)."""
    branch, dist = branch_layout(graph, persistence=persistence)
    keep = (branch >= 0) & (lab >= 0)
    table = np.zeros((int(branch.max()) + 1 if branch.size else 0, n_classes), dtype=np.int64)
    np.add.at(table, (branch[keep], lab[keep]), 1)
    seen = table.sum(axis=1) > 0
    major = np.where(seen, table.argmax(axis=1), -1)
    purity = float(table.max(axis=1).sum() / table.sum()) if table.sum() else 0.0
    return branch, dist, major, purity


def branch_counts(mesh: Any, labels: Any, n_classes: int, *, persistence: float = 0.05) -> tuple[np.ndarray, float]:
    """How many branches of the shape (:func:`~geodesic_tda.branches.branch_of`) each label
    is the majority of, and how pure the branches are: the fraction of branch vertices
    (``-1`` labels left out) whose label is their branch's majority.

    Returns
    -------
    counts : ndarray of int64, shape (n_classes,)
    purity : float
        1 when every branch is one part (fingers of a hand); about 0.5 on bodies, whose
        limbs hold several parts.
    """
    graph = _as_graph(mesh)
    lab = _as_class_labels(labels, graph.n_vertices, n_classes)
    _, _, major, purity = _branch_summary(graph, lab, n_classes, persistence)
    return np.bincount(major[major >= 0], minlength=n_classes).astype(np.int64), purity


def branch_layout_model(meshes: Any, labels: Any, n_classes: int, *, persistence: float = 0.05,
                        spread: float = 0.1) -> np.ndarray:
    """How far apart the branches of each pair of labels lie, learnt from labelled meshes.

    For each mesh, each branch takes its majority label and each pair of
    branches gives the distance between their bases
    (:func:`~geodesic_tda.branches.branch_layout`: geodesic, over the
    mesh's median base distance). For labels ``a`` and ``b`` the model holds
    the mean of those distances over every mesh and pair of branches
    labelled ``a`` and ``b``, and their standard deviation, at least
    ``spread`` times the mean (one hand does not tell how much another
    varies).

    Parameters
    ----------
    meshes : list of Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    labels : list of array_like of int
        Per-vertex labels ``0 .. n_classes-1`` of each mesh (``-1`` for none).
    n_classes : int
    persistence : float, default 0.05
    spread : float, default 0.1

    Returns
    -------
    ndarray of float64, shape (2, n_classes, n_classes)
        The means and standard deviations, symmetric; NaN for pairs never seen.
    """
    if len(meshes) != len(labels):
        raise ValueError(f"meshes and labels must have the same length, got {len(meshes)} and {len(labels)}")
    if isinstance(spread, bool) or not isinstance(spread, numbers.Real) or not spread > 0:
        raise ValueError(f"spread must be a number > 0, got {spread!r}")
    summaries = []
    for m, y in zip(meshes, labels):
        graph = _as_graph(m)
        summaries.append(_branch_summary(graph, _as_class_labels(y, graph.n_vertices, n_classes),
                                         n_classes, persistence))
    return _layout_model([(d, major) for _, d, major, _ in summaries], n_classes, spread)


def _layout_model(layouts, n_classes, spread=0.1):
    """:func:`branch_layout_model` from each mesh's (base distances, majority class per branch)."""
    total = np.zeros((n_classes, n_classes))
    square = np.zeros((n_classes, n_classes))
    count = np.zeros((n_classes, n_classes))
    for d, major in layouts:
        i, j = np.triu_indices(major.size, 1)
        ok = (major[i] >= 0) & (major[j] >= 0) & np.isfinite(d[i, j])
        a, b, v = major[i[ok]], major[j[ok]], d[i[ok], j[ok]]
        flat = np.minimum(a, b) * n_classes + np.maximum(a, b)  # upper triangle, mirrored below
        np.add.at(total.reshape(-1), flat, v)
        np.add.at(square.reshape(-1), flat, v * v)
        np.add.at(count.reshape(-1), flat, 1.0)
    for t in (total, square, count):
        t += np.triu(t, 1).T
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = total / count
        std = np.sqrt(np.maximum(square / count - mean * mean, 0.0))
    std = np.maximum(std, np.maximum(spread * mean, 1e-9))
    return np.stack([mean, std])


def _check_layout(layout, n_classes, weight):
    L = np.asarray(layout, dtype=np.float64)
    if L.shape != (2, n_classes, n_classes):
        raise ValueError(f"layout must be a (2, {n_classes}, {n_classes}) array (branch_layout_model), "
                         f"got {_describe(layout)}")
    seen = np.isfinite(L[0])
    if (np.isfinite(L[1]) != seen).any() or (L[1][seen] <= 0).any() or (L[0][seen] < 0).any():
        raise ValueError("layout must hold means >= 0 and standard deviations > 0, NaN in both for unseen pairs")
    if isinstance(weight, bool) or not isinstance(weight, numbers.Real) or not (np.isfinite(weight) and weight >= 0):
        raise ValueError(f"layout_weight must be a finite number >= 0, got {weight!r}")
    return L


def _layout_search(U, size, cap, penalty, dist, layout, weight, budget=50_000):
    """The labelling of the branches (rows of ``U``: ``-sum log p`` per label) of least
    unary + overflow + layout cost, over every labelling drawn from each branch's ``k``
    cheapest labels, ``k`` as large as ``budget`` labellings allow; the assignment
    without the layout term is a candidate too, so the result never costs more than it."""
    nb, n_classes = U.shape
    hung = _assign_groups_from_cost(U, size, cap, penalty)
    k = 1
    while k < n_classes and (k + 1) ** nb <= budget:
        k += 1
    cand = np.argsort(U, axis=1, kind="stable")[:, :k]
    combos = np.indices((k,) * nb).reshape(nb, -1).T
    lab = np.vstack([cand[np.arange(nb), combos], hung[None, :]])
    cost = _labelling_cost(lab, U, size, cap, penalty, dist, layout, weight)
    return lab[int(np.argmin(cost))]


def _labelling_cost(lab, U, size, cap, penalty, dist, layout, weight):
    """Cost of each row of ``lab`` (a label per branch): ``sum U``, ``penalty`` per vertex of
    the smallest branches beyond each label's ``cap``, and ``weight`` times the mean branch
    size times ``sum log(1 + z^2 / 2)`` over pairs of branches with ``z`` the base distance's
    deviation from the layout's mean for their labels in standard deviations (``UNSEEN_PAIR_Z``
    for labels never seen together)."""
    nb = U.shape[0]
    rows = np.arange(nb)[None, :]
    cost = U[rows, lab].sum(axis=1)
    for c in np.flatnonzero(cap < nb):
        on = lab == c
        excess = on.sum(axis=1) - cap[c]
        if not (excess > 0).any():
            continue
        sizes = np.where(on, size[None, :], 0.0)
        largest = np.sort(sizes, axis=1)[:, ::-1]  # label c's branches first, largest first
        kept = largest[:, :cap[c]].sum(axis=1)  # cap[c] branches at no penalty, the largest
        cost += np.where(excess > 0, penalty * (sizes.sum(axis=1) - kept), 0.0)
    if weight > 0 and nb > 1:
        mean, std = layout
        scale = weight * float(size.mean())
        for i, j in zip(*np.triu_indices(nb, 1)):
            if not np.isfinite(dist[i, j]):
                continue
            mu, sd = mean[lab[:, i], lab[:, j]], std[lab[:, i], lab[:, j]]
            ok = np.isfinite(mu)
            z = np.where(ok, (dist[i, j] - np.where(ok, mu, 0.0)) / np.where(ok, sd, 1.0), UNSEEN_PAIR_Z)
            cost += scale * np.log1p(0.5 * z * z)
    return cost


def assign_branches(mesh: Any, proba: Any, counts: Any, *, layout: Any = None, layout_weight: float = 0.2,
                    penalty: float = 2.0, persistence: float = 0.05) -> np.ndarray:
    """One label per branch of the shape, by the assignment of :func:`assign_regions`.

    The branches (:func:`~geodesic_tda.branches.branch_of`: the fingers of a hand
    above where they meet, seen from the shape's centre) take one label each, label
    ``c`` at most ``counts[c]`` of them at ``-sum log proba`` over their vertices, more
    at ``penalty`` nats per vertex; the trunk keeps the argmax. Where every branch is
    one part, this settles which finger is which as a whole: two fingers cannot both
    be the thumb.

    With a ``layout`` (:func:`branch_layout_model` of training meshes), the labelling
    must also put the branches where the training meshes had them: each pair of
    branches adds ``layout_weight`` times the mean branch size (in vertices) times
    ``log(1 + z^2 / 2)``, ``z`` the deviation of their base distance
    (:func:`~geodesic_tda.branches.branch_layout`) from the layout's mean for their
    labels, in its standard deviations (a robust cost: one odd pair cannot outweigh
    the rest; labels never seen together count as ``UNSEEN_PAIR_Z`` = 3 deviations). So a finger between the middle and the little finger is the ring
    finger even where the classifier's probabilities say index. The search is exact
    over every labelling when ``n_classes ** n_branches`` is at most 50,000 (a hand:
    6 ** 6 = 46,656); beyond, each branch's candidates are its cheapest labels, as many as
    fit in that budget, and the plain assignment is always a candidate.

    Returns
    -------
    ndarray of int64, shape (n_vertices,)
        A label (column of ``proba``) per vertex.
    """
    graph = _as_graph(mesh)
    P = _as_proba(proba, graph.n_vertices)
    return _branch_assignment(graph, P, counts, layout, layout_weight, penalty, persistence)[0]


def _branch_assignment(graph, P, counts, layout, layout_weight, penalty, persistence):
    """(:func:`assign_branches`' labels, the branch of each vertex, the label of each branch)."""
    cap = _check_counts(P, counts, penalty)
    lab = P.argmax(axis=1).astype(np.int64)
    if layout is None:
        branch = branch_of(graph, persistence=persistence)
    else:
        model = _check_layout(layout, P.shape[1], layout_weight)
        branch, dist = branch_layout(graph, persistence=persistence)
    if not (branch >= 0).any():
        return lab, branch, np.zeros(0, dtype=np.int64)
    nb = int(branch.max()) + 1
    inside = branch >= 0
    U, size = _group_costs(P, branch, nb)
    if layout is None or layout_weight == 0:
        new = _assign_groups_from_cost(U, size, cap, penalty)
    else:
        new = _layout_search(U, size, cap, penalty, dist, model, float(layout_weight))
    return np.where(inside, new[np.maximum(branch, 0)], lab), branch, new


def _int_array(x, size, low, message):
    """``x`` as an integer array of shape ``(size,)`` with values ``>= low``, or a ValueError
    ``message`` saying what it got."""
    a = np.asarray(x)
    if a.dtype == np.bool_ or not np.issubdtype(a.dtype, np.integer) or a.shape != (size,) or \
            (a.size and a.min() < low):
        raise ValueError(f"{message}, got {_describe(a)}")
    return a


def attach_branch_parts(mesh: Any, labels: Any, branch: Any, branch_labels: Any, *, max_rounds: int = 3) -> np.ndarray:
    """Relabel the regions of a branch's part that lie apart from every branch of that part.

    Where each branch of the shape has one part (:func:`assign_branches`), a
    region of vertices sharing a branch's label (a connected component of the
    labelling) that holds no vertex of a branch with that label is detached
    from the part: a patch of the middle finger's label at the base of the
    ring finger. Every such region takes the label most of its boundary edges
    lead to (all at once), ``max_rounds`` times or until none is left; a
    region with no boundary (a whole component of the mesh) is kept.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    labels : array_like of int, shape (n_vertices,)
        Labels ``>= 0``.
    branch : array_like of int, shape (n_vertices,)
        Each vertex's branch ``0 .. k-1``, ``-1`` for none
        (:func:`~geodesic_tda.branches.branch_of`).
    branch_labels : array_like of int, shape (k,)
        The label of each branch.
    max_rounds : int, default 3

    Returns
    -------
    ndarray of int64, shape (n_vertices,)

    Examples
    --------
    >>> from geodesic_tda.segmentation import attach_branch_parts
    >>> strip = ([[i, j, 0] for i in range(5) for j in range(2)],
    ...          [[2 * i, 2 * i + 2, 2 * i + 1] for i in range(4)]
    ...          + [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(4)])
    >>> branch = [0, 0, -1, -1, -1, -1, -1, -1, 1, 1]    # two branches at the ends
    >>> labels = [1, 1, 0, 0, 2, 2, 0, 0, 2, 2]          # a patch of branch 1's label in the middle
    >>> attach_branch_parts(strip, labels, branch, [1, 2]).tolist()
    [1, 1, 0, 0, 0, 0, 0, 0, 2, 2]
    """
    graph = _as_graph(mesh)
    n = graph.n_vertices
    lab = _int_array(labels, n, 0, f"labels must be {n} integer labels >= 0 (one per vertex)")
    br = _int_array(branch, n, -1, f"branch must be {n} integer branch indices >= -1 (one per vertex)")
    k = int(br.max()) + 1 if br.size else 0
    own = _int_array(branch_labels, k, 0, f"branch_labels must be {k} integer labels >= 0 (one per branch)")
    if isinstance(max_rounds, bool) or not isinstance(max_rounds, numbers.Integral) or max_rounds < 0:
        raise ValueError(f"max_rounds must be an int >= 0, got {max_rounds!r}")
    lab = lab.astype(np.int64)
    if k == 0:
        return lab
    edges = graph.edges
    n_labels = int(max(lab.max(), own.max())) + 1
    branch_part = np.zeros(n_labels, dtype=bool)
    branch_part[own] = True
    inside = br >= 0
    for _ in range(int(max_rounds)):
        n_comp, comp = _label_components(edges, lab)
        comp_label = np.zeros(n_comp, dtype=np.int64)
        comp_label[comp] = lab
        # a region is attached when one of its vertices lies on a branch of its own label
        attached = np.zeros(n_comp, dtype=bool)
        mine = inside & (own[np.maximum(br, 0)] == lab)
        attached[comp[mine]] = True
        stray = branch_part[comp_label] & ~attached
        new = _region_votes(edges, lab, comp, n_comp, stray, np.ones(n_comp, dtype=bool), n_labels)
        if not (new >= 0).any():
            break
        lab = np.where(new[comp] >= 0, new[comp], lab)
    return lab


def neighbourhood_features(mesh: Any, X: Any, steps: Any = (4, 16)) -> np.ndarray:
    """Multi-scale features: ``X`` next to its averages over growing neighbourhoods.

    ``[X, W^k1 X, W^k2 X, ...]`` for ``steps = (k1, k2, ...)``, with ``W`` the
    neighbour averaging of :func:`smooth_probabilities` (weights ``1 / edge
    length``): ``W^k X`` averages the signature vectors of a vertex's
    geodesic neighbourhood of about ``sqrt(k)`` edges, so a vertex also sees
    the signatures around it (the same smoothing, done in feature space).

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    X : array_like, shape (n_vertices, n_features)
    steps : sequence of int, default (4, 16)
        Increasing numbers of averaging steps; empty gives ``X``.

    Returns
    -------
    ndarray, shape (n_vertices, n_features * (1 + len(steps)))

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.segmentation import neighbourhood_features
    >>> path = ([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0]], [[0, 1, 3], [1, 2, 3]])
    >>> neighbourhood_features(path, np.eye(4)[:, :1], steps=(1,)).round(3).tolist()
    [[1.0, 0.0], [0.0, 0.369], [0.0, 0.0], [0.0, 0.208]]
    """
    graph = _as_graph(mesh)
    X = np.asarray(X, dtype=np.float64)
    if X.ndim != 2 or X.shape[0] != graph.n_vertices:
        raise ValueError(f"X must have one row per vertex, shape ({graph.n_vertices}, n_features), "
                         f"got shape {X.shape}")
    steps = tuple(steps)
    if any(isinstance(k, bool) or not isinstance(k, numbers.Integral) or k < 1 for k in steps) or \
            list(steps) != sorted(set(steps)):
        raise ValueError(f"steps must be increasing ints >= 1, got {steps!r}")
    out, Y, done = [X], X, 0
    W = _walk_matrix(graph) if steps else None
    for k in steps:
        for _ in range(int(k) - done):
            Y = W @ Y
        done = int(k)
        out.append(Y)
    return np.hstack(out)


def cotangent_laplacian(mesh: Any) -> sp.csr_matrix:
    """The cotangent Laplacian ``L`` of a triangle mesh, ``(n, n)``, symmetric positive
    semi-definite: ``L[i, j] = -(cot a + cot b) / 2`` over the angles facing edge ``ij``,
    rows summing to 0 (the stiffness matrix of linear finite elements). Faces of no area
    (their angles' sines vanish) add nothing."""
    m = as_mesh(mesh)
    V, F = m.vertices, m.faces
    n = m.n_vertices
    rows, cols, vals = [], [], []
    for k in range(3):
        i, j, o = F[:, k], F[:, (k + 1) % 3], F[:, (k + 2) % 3]
        a, b = V[i] - V[o], V[j] - V[o]
        cross = np.linalg.norm(np.cross(a, b), axis=1)
        dot = np.einsum("ij,ij->i", a, b)
        ok = cross > 1e-12 * np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
        c = np.where(ok, 0.5 * dot / np.where(ok, cross, 1.0), 0.0)
        rows += [i, j]
        cols += [j, i]
        vals += [c, c]
    W = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    return (sp.diags(np.asarray(W.sum(axis=1)).ravel()) - W).tocsr()


def heat_features(mesh: Any, X: Any, radii: Any = (0.016, 0.032), *, scale: float | None = None) -> np.ndarray:
    """Multi-scale features: ``X`` next to its heat-diffused averages at growing radii.

    ``[X, H_1 X, H_2 X, ...]`` with ``H = (M + t L)^-1 M`` one implicit step of the
    heat equation on the surface (``L`` the :func:`cotangent_laplacian`, ``M`` the
    lumped mass, :meth:`Mesh.vertex_areas`), ``t = (r scale)^2 / 2`` so that ``r`` is
    about the reach in units of ``scale`` (default the geodesic diameter). Unlike
    :func:`neighbourhood_features`, whose reach is a number of edges, the average
    covers the same piece of surface on a coarse or fine, even or uneven
    triangulation. Vertices in no face keep their own row.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    X : array_like, shape (n_vertices, n_features)
    radii : sequence of float, default (0.016, 0.032)
        Increasing radii in ``(0, 1)``, in units of ``scale``; empty gives ``X``.
    scale : float, optional
        Default :func:`mesh_scale` (the geodesic diameter).

    Returns
    -------
    ndarray, shape (n_vertices, n_features * (1 + len(radii)))

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.datasets import make_humanoid
    >>> from geodesic_tda.segmentation import heat_features
    >>> lm = make_humanoid(1000, seed=0)
    >>> H = heat_features(lm, np.ones((lm.n_vertices, 1)), (0.05,))
    >>> H.shape == (lm.n_vertices, 2), bool(np.allclose(H, 1.0))  # averages of a constant
    (True, True)
    """
    graph = _as_graph(mesh)
    X = np.asarray(X, dtype=np.float64)
    if X.ndim != 2 or X.shape[0] != graph.n_vertices:
        raise ValueError(f"X must have one row per vertex, shape ({graph.n_vertices}, n_features), "
                         f"got shape {X.shape}")
    radii = _heat_radii(radii, "radii")
    scale = as_scale(scale)
    return _heat_operator(graph, radii, scale)(X) if radii else X


def _heat_operator(graph: MeshGraph, radii: tuple, scale: float | None = None):
    """``X -> heat_features(graph, X, radii, scale=scale)`` (checked arguments), each
    radius' system factorized once."""
    from scipy.sparse.linalg import splu

    if scale is None:
        scale = mesh_scale(graph, "diameter")
    m = graph.mesh.vertex_areas()
    mass = np.where(m > 0, m, 1.0)  # a vertex in no face: its own row, kept
    L = cotangent_laplacian(graph.mesh)
    solvers = [splu((sp.diags(mass) + (r * float(scale)) ** 2 / 2.0 * L).tocsc(), permc_spec="COLAMD")
               for r in radii]

    def apply(X):
        X = np.asarray(X, dtype=np.float64)
        return np.hstack([X] + [lu.solve(mass[:, None] * X) for lu in solvers])

    return apply


def _heat_radii(radii: Any, name: str) -> tuple:
    if isinstance(radii, (str, bytes)) or not hasattr(radii, "__iter__"):
        raise TypeError(f"{name} must be a tuple of radii, got {_describe(radii)}")
    radii = tuple(radii)
    if any(isinstance(r, bool) or not isinstance(r, numbers.Real) or not 0 < r < 1 for r in radii) or \
            list(radii) != sorted(set(radii)):
        raise ValueError(f"{name} must be increasing numbers in (0, 1) (fractions of the diameter), got {radii!r}")
    return tuple(float(r) for r in radii)


# ---------------------------------------------------------------------------------------------
# the segmenter
# ---------------------------------------------------------------------------------------------
def _as_label_array(labels: Any, n: int, name: str) -> np.ndarray:
    arr = np.asarray(labels)
    if arr.dtype == np.bool_ or not (np.issubdtype(arr.dtype, np.integer) or arr.size == 0):
        if np.issubdtype(arr.dtype, np.floating) and np.array_equal(arr, np.round(arr)):
            arr = arr.astype(np.int64)
        else:
            raise TypeError(f"{name} must be integer part labels (-1 = unlabelled), got {_describe(arr)}")
    if arr.ndim != 1 or arr.shape[0] != n:
        raise ValueError(f"{name} must have one label per vertex, shape ({n},), got shape {arr.shape}")
    arr = arr.astype(np.int64)
    if arr.size and arr.min() < -1:
        raise ValueError(f"{name} must be >= 0, or -1 for an unlabelled vertex, got {int(arr.min())}")
    return arr


_SIGN_PATTERNS = np.array([[a, b, c] for a in (1.0, -1.0) for b in (1.0, -1.0) for c in (1.0, -1.0)])


def _class_centroids(X, classes, n_classes):
    """Mean row of ``X`` for each class index ``0..n_classes-1`` (NaN rows for absent ones)."""
    out = np.full((n_classes, X.shape[1]), np.nan)
    count = np.bincount(classes, minlength=n_classes)
    for a in range(X.shape[1]):
        total = np.bincount(classes, weights=X[:, a], minlength=n_classes)
        out[count > 0, a] = total[count > 0] / count[count > 0]
    return out


def _nearest_signs(cent, ref):
    """The axis sign pattern (of the 8, no flip first) that brings the centroids ``cent``
    nearest ``ref`` (squared distances over the parts both have)."""
    both = ~(np.isnan(cent).any(axis=1) | np.isnan(ref).any(axis=1))
    if not both.any():
        return _SIGN_PATTERNS[0]
    cost = [np.sum((s * cent[both] - ref[both]) ** 2) for s in _SIGN_PATTERNS]
    return _SIGN_PATTERNS[int(np.argmin(cost))]


class VertexSegmenter(ClassifierMixin, BaseEstimator):
    """Predict the part label of every vertex of a mesh from its topological signature.

    ``fit`` samples labelled vertices of the training meshes, computes their
    normalized signatures (:func:`signatures`, only at the sampled vertices),
    vectorizes them and trains the classifier. ``predict_proba`` computes the
    signatures of every vertex of a mesh, classifies them and smooths the
    probabilities over the mesh (:func:`smooth_probabilities`).

    Parameters
    ----------
    vectorizer : transformer, optional
        Takes a :class:`DiagramSet` (or list of diagrams) to a 2-D array, e.g.
        ``make_pipeline(DiagramSelector(use=True), DiagramScaler(...),
        Silhouette())``; default :func:`default_vectorizer`. Cloned at fit.
    classifier : classifier, optional
        Any scikit-learn classifier (random forest, kNN, SVM, a pipeline with
        a scaler...); default ``ExtraTreesClassifier(n_estimators=300)``.
        Cloned at fit.
    neighbourhood : tuple of float or tuple of int, default (0.016, 0.032)
        Averages of the feature vectors over growing neighbourhoods, appended
        to them: floats in ``(0, 1)`` are radii of heat diffusion on the
        surface in geodesic diameters (:func:`heat_features`: the same piece
        of surface on any triangulation); ints are steps of neighbour
        averaging along the edges (:func:`neighbourhood_features`, the
        earlier default ``(4, 16)``, about 2 and 4 edges); ``()`` or ``None``
        for the vertex's own features only. Leave-one-mesh-out on the
        Labeled PSB (``benchmarks/results/bench_segmentation.md``), walks
        ``(4, 16)`` -> heat ``(0.016, 0.032)``, with area-weighted profiles:
        Human 0.896 -> 0.899, Hand 0.921 -> 0.923, Ant 0.980 -> 0.979,
        Airplane 0.934 -> 0.930; within-mesh Human 0.963 / 0.940 -> 0.964 /
        0.943; a 10k-vertex prediction 0.9 s slower (two sparse LU
        factorizations and their solves). Earlier, the walks, on the Labeled PSB leave-one-mesh-out
        benchmark (1000 training vertices per mesh) ``(4, 16)`` raised Ant
        0.966 -> 0.972, Hand 0.730 -> 0.744, Airplane 0.799 -> 0.809 and
        cost Human 0.893 -> 0.889. It needs the signatures of every vertex
        of the training meshes, not only of the sampled ones.
    smoothing : {"vote", "crf", "none"} or None, default "vote"
        ``None`` is ``"none"``.
    smoothing_iter : int, default 20
    smoothing_strength : float, default 0.9
        20 x 0.9 against the earlier 100 x 0.98 (Labeled PSB, screening of
        ``benchmarks/results/bench_segmentation.md``): within-mesh 5%
        Human mean 0.956 -> 0.961, worst mesh 0.926 -> 0.935 (the wider
        smoothing moves part boundaries); leave-one-mesh-out within 0.002
        either way on Human, Hand, Airplane, -0.0015 on Ant.
    normalize : {"diameter", "area", "none"}, default "diameter"
        See :func:`mesh_scale`.
    train_size : float or int, default 2000
        A float in ``(0, 1]`` is the fraction of each mesh's labelled
        vertices to train on (the 2015 study used 0.05); an int is a number
        of vertices per mesh (all of them if the mesh has fewer). Vertices
        labelled ``-1`` are never used.
    balance : {None, "sample", "weight"}, default None
        ``"sample"`` draws ``train_size / n_parts`` vertices from every part
        of a mesh (all of a smaller part); ``"weight"`` keeps the uniform
        sample and passes ``sample_weight`` inversely proportional to the
        class frequencies to the classifier.
    diagram_options : dict, optional
        ``essential``, ``min_persistence``, ``max_pairs`` for
        :meth:`MeshGraph.diagrams`.
    random_state : int, Generator or None
        Seeds the vertex sampling and the default classifier.
    n_jobs : int, optional
        Threads for the engine and for the default classifier.
    distance_profile : int, default 20
        With ``N > 0``, append to each vertex's vectorized signature the
        profile of its geodesic distances (:meth:`MeshGraph.distance_profile`:
        the quantiles at levels ``1/N, ..., 1`` and the mean, divided by the
        mesh's scale), before the neighbourhood averages; 0 for none. It
        needs a mesh (not only signatures); :meth:`fit` and :meth:`predict`
        read the profiles off the Dijkstra runs of the signatures
        (:meth:`MeshGraph.diagrams_and_profiles`), so they cost almost
        nothing (a 10k-vertex prediction took 4.01 s with them, 3.98 s
        without, when they were added); the
        ``*_signatures`` methods compute them in one more run per vertex.
        Leave-one-mesh-out on the Labeled PSB
        (``benchmarks/results/bench_segmentation.md``), 0 -> 20: Hand 0.765
        -> 0.798, Airplane 0.797 -> 0.810, Ant 0.974 both, Human 0.891 ->
        0.886; within-mesh Human 0.961 / worst mesh 0.936 both.
    profile_weights : {"area", None}, default "area"
        How the vertices count in the distance profile: ``"area"``, each
        with its share of the surface (:meth:`Mesh.vertex_areas`), so the
        profile is the distribution of the geodesic distance over the
        surface, the same on a coarse or fine, even or uneven triangulation
        of a shape; ``None``, each vertex once (a mesh with a densely
        meshed head then has a profile skewed towards its head). Stray
        vertices in no face (no area) count once each.
        Leave-one-mesh-out on the Labeled PSB
        (``benchmarks/results/bench_segmentation.md``), None -> "area":
        Human 0.891 -> 0.896 (mesh 2 0.851 -> 0.882), Hand 0.915 -> 0.921,
        Ant 0.980 both, Airplane 0.936 -> 0.934; within-mesh Human 0.964 /
        0.941 -> 0.963 / 0.940 (with the walks); the same time.
    smoothing_crease : float, default 3.0
        ``>= 0``: the smoothing averages less across concave creases
        (:func:`smooth_probabilities`' ``crease``, :func:`crease_strength`),
        so a predicted part boundary settles on the crease near it, where
        parts tend to meet; 0 for the edge lengths only (the earlier
        behaviour). On the Labeled PSB
        (``benchmarks/results/bench_segmentation.md``, full runs), 0 -> 3:
        leave-one-mesh-out Human 0.8995 -> 0.905, Hand 0.923 -> 0.926, Ant
        0.979 -> 0.984, Airplane 0.930 -> 0.932; within-mesh Human 0.964 /
        worst mesh 0.943 -> 0.966 / 0.955; a 10k-vertex prediction 0.1 s
        slower.
    assign_regions : bool, default True
        After island removal, relabel whole regions so that each part has
        as many connected regions as it has in the training meshes (the
        median count, regions of at least 1% of the vertices;
        :func:`assign_regions`, learnt counts in ``region_counts_``).
        Leave-one-mesh-out on the Labeled PSB
        (``benchmarks/results/bench_segmentation.md``), False -> True over
        the other defaults (with ``branch_layout``): Airplane 0.929 ->
        0.936, Human 0.891, Ant 0.980 and Hand 0.911 unchanged; within-mesh
        Human unchanged (0.964 / 0.941). Before the branch assignment it
        had given Hand 0.836 -> 0.841, and without the local shape and the
        frame Airplane 0.810 -> 0.828 and Hand 0.798 -> 0.794 (two fingers
        given one label often touch at the palm: one region).
    local_shape : bool, default True
        Append to each vertex's features its local extrinsic shape
        (:func:`~geodesic_tda.shape.local_shape_features`: the thickness of
        the solid along the inward normal and local PCA at 4 radii, 22
        columns, lengths over the geodesic diameter), before the
        neighbourhood averages. The signatures see where a vertex sits among
        the shape's extremities, not how thick the shape is there: a wing
        root and the fuselage beside it differ mostly in thickness.
        Leave-one-mesh-out on the Labeled PSB
        (``benchmarks/results/bench_segmentation.md``), False -> True:
        Airplane 0.810 -> 0.929, Ant 0.974 -> 0.980, Human 0.886 -> 0.889,
        Hand 0.798 -> 0.801; within-mesh Human 0.961 both. It needs the
        mesh; its cost grows as vertices x 6000 surface samples.
    global_frame : bool, default True
        Append each vertex's coordinates in the shape's principal frame
        (:func:`~geodesic_tda.shape.frame_features`, 4 columns; mirror
        images agree), before the neighbourhood averages. Global and
        pose-dependent: where the vertex sits in the whole shape (which
        side of a hand, the thumb's or the little finger's). Leave-one-mesh-
        out on the Labeled PSB, with the local shape, False -> True: Hand
        0.801 -> 0.836, Airplane 0.929 -> 0.930, Human 0.889 and Ant 0.980
        both.
    branches : bool, default False
        Append what branch of the shape each vertex is on
        (:func:`~geodesic_tda.branches.branch_features`: persistence-based
        clusters of the geodesic distance from the shape's centre, 7
        columns: the branch tip's frame coordinates, its distance from the
        centre, the branch's length, the vertex's position along it and its
        own distance), after the frame, before the neighbourhood averages.
        Every vertex of a finger shares its tip's columns. Leave-one-mesh-
        out (before ``face_vote`` and ``assign_branches`` were defaults):
        Hand 0.836 -> 0.823, Ant 0.980 -> 0.979, Human 0.889 and Airplane
        0.929 unchanged; not a default.
    assign_branches : bool, default True
        Before smoothing, give each branch of the shape one label
        (:func:`assign_branches`: the fingers of a hand above where they
        meet, seen from the shape's centre, by a min-cost assignment with
        the number of branches each part had in the training meshes,
        ``branch_counts_``), when the training meshes' branches are single
        parts: ``branch_purity_`` (:func:`branch_counts`) at least
        ``BRANCH_PURITY`` (0.95; Labeled PSB Hand 0.99, Ant 0.98, Airplane
        0.90, Human 0.58, so bodies and airplanes are left as they are).
        Two fingers can then no longer both be the thumb. After smoothing,
        a region of a branch's label that touches no branch of that label (a
        patch of the middle finger's label at the base of the ring finger)
        takes the label around it (:func:`attach_branch_parts`). Leave-one-
        mesh-out on the Labeled PSB (``benchmarks/results/bench_segmentation.md``),
        False -> True: Hand 0.836 -> 0.887, Ant 0.980 -> 0.979, Human and
        Airplane untouched (below the bar); the detached regions then Hand
        0.911 -> 0.915 (with ``branch_layout``).
    branch_layout : float, default 0.2
        With ``assign_branches``, the weight of where the branches sit around
        the trunk: the training meshes' distances between the bases of each
        pair of labelled branches (``branch_layout_``,
        :func:`branch_layout_model`: the thumb's base is next to the index
        finger's, far from the little finger's) enter the assignment's cost
        (``layout_weight`` of :func:`assign_branches`); 0 for none.
        Leave-one-mesh-out on the Labeled PSB, 0 -> 0.2: Hand 0.887 ->
        0.911 (mesh 188, whose little finger the classifier took for the
        index finger, 0.677 -> 0.915; no other hand changes), Ant unchanged;
        0.1 to 0.3 give the same labels.
    align_frame : bool, default False
        With ``global_frame``: orient the frame's axes by the parts rather
        than by the moments alone. At fit, each training mesh's axes are
        flipped (8 sign patterns, mirror images included) to bring its
        per-part centroids nearest the others' mean (``frame_signs_``,
        ``frame_reference_``); at prediction, the axes are flipped towards
        that reference by the centroids of the predicted parts, and the
        classifier runs again (at most 4 rounds, usually 1 or 2). An axis
        along which the shape is nearly symmetric (a hand's length: third
        moments of 0.01 to 0.16) takes an arbitrary sign from the moments.
        Leave-one-mesh-out (before ``face_vote`` and ``assign_branches``
        were defaults): Hand 0.836 -> 0.838, Airplane 0.930 -> 0.933, Ant
        0.980 -> 0.979, Human unchanged; not a default.
    face_vote : bool, default True
        Last, each vertex takes the label of the area-weighted majority of
        its incident faces, a face the argmax of its corners' mean
        probabilities (:func:`face_vote`): the rule by which per-face ground
        truth gives vertex labels, so a vertex on a part boundary takes the
        part covering most of the area around it. Probabilities are
        exchanged as for ``min_island``. Within-mesh Human 5% (the same
        benchmark), False -> True: mean 0.961 -> 0.964, worst mesh 0.935 ->
        0.941; leave-one-mesh-out Human 0.889 -> 0.891, the others within
        0.001.
    min_island : float, default 0.01
        After smoothing, islands of a predicted label smaller than this
        fraction of the vertices take the label around them
        (:func:`remove_islands`; 0 for none). The probabilities of such a
        vertex's old and new label are exchanged, so ``predict`` stays the
        argmax of ``predict_proba``. Leave-one-mesh-out screening: Hand
        +0.005, Ant and Airplane +0.001, Human and within-mesh unchanged;
        0.02 already erased true small parts.

    Attributes
    ----------
    classes_ : ndarray
    vectorizer_, classifier_ : the fitted clones
    n_features_ : int
    train_vertices_ : list of ndarray
        The vertices sampled from each training mesh.
    region_counts_ : ndarray
        With ``assign_regions``: regions per class.
    branch_counts_, branch_purity_ : ndarray, float
        With ``assign_branches``: branches per class and how pure the
        training meshes' branches are (the bar is ``BRANCH_PURITY``).
    branch_layout_ : ndarray, shape (2, n_classes, n_classes)
        With ``assign_branches``: :func:`branch_layout_model` of the training
        meshes (means and standard deviations of the base distances).
    frame_classes_, frame_reference_, frame_signs_ : ndarray
        With ``align_frame``: the classes, their aligned mean centroids in
        the frame and each training mesh's axis signs.

    Notes
    -----
    ``fit``/``predict`` take lists of meshes, so :class:`GridSearchCV` splits
    meshes (across-mesh cross-validation); :meth:`score` is the mean over
    meshes of the per-vertex accuracy. :meth:`fit_signatures` and
    :meth:`predict_proba_signatures` take precomputed (normalized)
    signatures, to reuse them over many fits.
    """

    def __init__(self, vectorizer=None, classifier=None, neighbourhood=(0.016, 0.032), smoothing="vote",
                 smoothing_iter=20, smoothing_strength=0.9, normalize="diameter", train_size=2000,
                 balance=None, diagram_options=None, random_state=None, n_jobs=None, min_island=0.01,
                 distance_profile=20, assign_regions=True, local_shape=True, global_frame=True,
                 face_vote=True, align_frame=False, branches=False, assign_branches=True,
                 branch_layout=0.2, profile_weights="area", smoothing_crease=3.0):
        self.vectorizer = vectorizer
        self.classifier = classifier
        self.neighbourhood = neighbourhood
        self.smoothing = smoothing
        self.smoothing_iter = smoothing_iter
        self.smoothing_strength = smoothing_strength
        self.normalize = normalize
        self.train_size = train_size
        self.balance = balance
        self.diagram_options = diagram_options
        self.random_state = random_state
        self.n_jobs = n_jobs
        self.min_island = min_island
        self.distance_profile = distance_profile
        self.assign_regions = assign_regions
        self.local_shape = local_shape
        self.global_frame = global_frame
        self.face_vote = face_vote
        self.align_frame = align_frame
        self.branches = branches
        self.assign_branches = assign_branches
        self.branch_layout = branch_layout
        self.profile_weights = profile_weights
        self.smoothing_crease = smoothing_crease

    # -- parameters ------------------------------------------------------------------------
    def _options(self) -> dict:
        opts = dict(self.diagram_options or {})
        bad = set(opts) - {"essential", "min_persistence", "max_pairs"}
        if bad:
            raise ValueError(
                f"diagram_options may hold 'essential', 'min_persistence', 'max_pairs', got {sorted(bad)}"
            )
        opts["n_threads"] = as_n_threads(self.n_jobs, "n_jobs")
        return opts

    def _check_params(self) -> None:
        as_choice(self.normalize, NORMALIZATIONS, "normalize")
        as_choice("none" if self.smoothing is None else self.smoothing, SMOOTHINGS, "smoothing")
        if self.balance not in (None, "sample", "weight"):
            raise ValueError(f"balance must be None, 'sample' or 'weight', got {self.balance!r}")
        m = self.min_island
        if isinstance(m, bool) or not isinstance(m, numbers.Real) or not 0 <= m < 1:
            raise ValueError(f"min_island must be a fraction of the vertex count in [0, 1), got {m!r}")
        t = self.train_size
        if isinstance(t, bool) or not isinstance(t, numbers.Real):
            raise TypeError(f"train_size must be a fraction in (0, 1] or an int >= 1, got {_describe(t)}")
        if isinstance(t, numbers.Integral):
            if t < 1:
                raise ValueError(f"train_size must be an int >= 1 or a fraction in (0, 1], got {t}")
        elif not 0 < t <= 1:
            raise ValueError(f"train_size must be an int >= 1 or a fraction in (0, 1], got {t}")
        if not isinstance(self.assign_regions, (bool, np.bool_)):
            raise TypeError(f"assign_regions must be True or False, got {_describe(self.assign_regions)}")
        for name in ("local_shape", "global_frame", "face_vote", "align_frame", "branches", "assign_branches"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise TypeError(f"{name} must be True or False, got {_describe(getattr(self, name))}")
        w = self.branch_layout
        if isinstance(w, bool) or not isinstance(w, numbers.Real) or not (np.isfinite(w) and w >= 0):
            raise ValueError(f"branch_layout must be a finite number >= 0 (0 for none), got {_describe(w)}")
        if self.align_frame and not self.global_frame:
            raise ValueError("align_frame=True orients the frame coordinates of global_frame=True; "
                             "set global_frame=True or align_frame=False")
        dp = self.distance_profile
        if isinstance(dp, bool) or not isinstance(dp, numbers.Integral) or dp < 0:
            raise ValueError(f"distance_profile must be an int >= 0 (quantile levels; 0: off), got {dp!r}")
        c = self.smoothing_crease
        if isinstance(c, bool) or not isinstance(c, numbers.Real) or not (np.isfinite(c) and c >= 0):
            raise ValueError(f"smoothing_crease must be a finite number >= 0 (0: off), got {_describe(c)}")
        if self.profile_weights not in ("area", None):
            raise ValueError(f"profile_weights must be 'area' or None, got {_describe(self.profile_weights)}")
        self._steps()
        self._options()

    def _needs_mesh(self) -> str:
        """Why features need the mesh beside the signatures ('' if they do not)."""
        if self._steps():
            return f"neighbourhood={self._steps()!r} averages features over each mesh"
        if self.distance_profile:
            return f"distance_profile={self.distance_profile!r} reads distances on each mesh"
        for name in ("local_shape", "global_frame", "branches"):
            if getattr(self, name):
                return f"{name}=True reads the shape of each mesh"
        return ""

    def _has_columns(self) -> bool:
        """Whether per-vertex columns (:meth:`_columns`) follow the vectorized signatures."""
        return bool(self.distance_profile or self.local_shape or self.global_frame or self.branches)

    def _steps(self) -> tuple:
        """``neighbourhood`` checked: increasing ints (walk steps) or increasing floats in
        (0, 1) (heat radii), () for none."""
        steps = () if self.neighbourhood is None else self.neighbourhood
        if isinstance(steps, (str, bytes)) or not hasattr(steps, "__iter__"):
            raise TypeError(f"neighbourhood must be a tuple of averaging steps or heat radii, got {_describe(steps)}")
        steps = tuple(steps)
        ints = all(isinstance(k, numbers.Integral) and not isinstance(k, bool) for k in steps)
        floats = all(isinstance(k, numbers.Real) and not isinstance(k, (bool, numbers.Integral)) for k in steps)
        if steps and ints and all(k >= 1 for k in steps) and list(steps) == sorted(set(steps)):
            return tuple(int(k) for k in steps)
        if steps and floats and all(0 < k < 1 for k in steps) and list(steps) == sorted(set(steps)):
            return tuple(float(k) for k in steps)
        if steps:
            raise ValueError(f"neighbourhood must be increasing ints >= 1 (steps of neighbour averaging) or "
                             f"increasing floats in (0, 1) (heat diffusion radii, fractions of the geodesic "
                             f"diameter), got {steps!r}")
        return ()

    def _neighbourhood(self, graph, X, ds=None):
        """``X`` with its neighbourhood averages: :func:`heat_features` for radii,
        :func:`neighbourhood_features` for steps (``X`` alone for none)."""
        return self._neighbourhood_operator(graph, ds)(X)

    def _neighbourhood_operator(self, graph, ds=None):
        """The function ``X -> _neighbourhood(graph, X)``, set up once for ``graph``; the heat
        radii's diameter is the scale of the signatures ``ds`` when they were divided by it
        (as :meth:`_vectors` reuses it), else computed."""
        steps = self._steps()
        if not steps:
            return lambda X: X
        if isinstance(steps[0], float):
            scale = ds.metadata.get("scale") if ds is not None and self.normalize == "diameter" else None
            return _heat_operator(graph, steps, scale)
        return lambda X: neighbourhood_features(graph, X, steps)

    def _rng(self) -> np.random.Generator:
        rs = self.random_state
        if isinstance(rs, np.random.RandomState):
            return np.random.default_rng(rs.randint(2**31))
        return np.random.default_rng(rs)

    # -- inputs ----------------------------------------------------------------------------
    @staticmethod
    def _meshes_and_labels(meshes, labels):
        if isinstance(meshes, (Mesh, LabeledMesh, MeshGraph)) or (
            isinstance(meshes, tuple) and len(meshes) == 2 and not isinstance(meshes[0], (Mesh, LabeledMesh))
            and np.ndim(meshes[0]) == 2
        ):
            raise TypeError("meshes must be a list of meshes; wrap a single mesh in a list: [mesh]")
        if isinstance(meshes, (str, bytes)) or not hasattr(meshes, "__len__"):
            raise TypeError(f"meshes must be a list of meshes, got {_describe(meshes)}")
        meshes = list(meshes)
        if not meshes:
            raise ValueError("meshes is empty: give at least one training mesh")
        if labels is None:
            if not all(isinstance(m, LabeledMesh) for m in meshes):
                raise ValueError("labels are required unless every mesh is a LabeledMesh")
            labels = [m.vertex_labels for m in meshes]
        labels = list(labels)
        if len(labels) != len(meshes):
            raise ValueError(f"got {len(meshes)} meshes but {len(labels)} label arrays")
        return meshes, labels

    def _sample(self, labels: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        labelled = np.flatnonzero(labels >= 0)
        t = self.train_size
        size = (int(min(t, labelled.size)) if isinstance(t, numbers.Integral)
                else int(round(t * labelled.size)))
        size = max(1, size) if labelled.size else 0
        if self.balance == "sample" and labelled.size:
            parts = np.unique(labels[labelled])
            per = max(1, size // parts.size)
            chosen = []
            for c in parts:
                members = labelled[labels[labelled] == c]
                chosen.append(rng.choice(members, min(per, members.size), replace=False))
            return np.sort(np.concatenate(chosen))
        return np.sort(rng.choice(labelled, size, replace=False))

    # -- fitting ---------------------------------------------------------------------------
    def fit(self, meshes, labels=None):
        """Train on a sample of the labelled vertices of ``meshes``.

        Parameters
        ----------
        meshes : list of Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
        labels : list of array_like of int, optional
            One label per vertex of each mesh, ``-1`` for vertices not to train
            on; default the ``vertex_labels`` of LabeledMesh inputs.

        Returns
        -------
        self
        """
        self._check_params()
        meshes, labels = self._meshes_and_labels(meshes, labels)
        rng = self._rng()
        steps = self._steps()
        items, chosen = [], []
        for i, (m, y) in enumerate(zip(meshes, labels)):
            graph = _as_graph(m)
            y = _as_label_array(y, graph.n_vertices, f"labels[{i}]")
            idx = self._sample(y, rng)
            if idx.size == 0:
                raise ValueError(f"labels[{i}] has no labelled vertex (all are -1)")
            if steps:  # neighbourhood averages need the signatures of every vertex
                items.append((*self._signatures(graph), y[idx], idx, graph))
            else:
                items.append((*self._signatures(graph, idx), y[idx], None, graph))
            chosen.append(idx)
        self._fit_vectors(items, rng)
        self.train_vertices_ = chosen
        if self.assign_regions:
            self._fit_region_counts([(it[4], y) for it, y in zip(items, labels)])
        if self.assign_branches:
            self._fit_branch_counts([(it[4], y) for it, y in zip(items, labels)])
        return self

    def fit_signatures(self, signatures, labels, meshes=None, *, _profiles=None):
        """Train on precomputed signatures, sampled like :meth:`fit` does.

        Parameters
        ----------
        signatures : list of DiagramSet
            From :func:`signatures` with this segmenter's ``normalize``.
        labels : list of array_like of int
            One label per diagram (``-1``: not to train on).
        meshes : list of meshes or MeshGraph, optional
            Needed with ``neighbourhood`` (then every signature set holds
            every vertex of its mesh, in vertex order).

        Returns
        -------
        self
        """
        self._check_params()
        if isinstance(signatures, DiagramSet):
            raise TypeError("signatures must be a list of DiagramSet, one per mesh; wrap it in a list")
        signatures, labels = list(signatures), list(labels)
        if not signatures or len(signatures) != len(labels):
            raise ValueError(f"got {len(signatures)} signature sets and {len(labels)} label arrays")
        steps = self._steps()
        why = self._needs_mesh()
        if not why and self.assign_regions:
            why = "assign_regions=True counts part regions on each mesh"
        if not why and self.assign_branches:
            why = "assign_branches=True counts the parts of each mesh's branches"
        if why:
            if meshes is None:
                raise ValueError(
                    f"{why}: pass the meshes (fit_signatures(signatures, labels, meshes)), or set "
                    "neighbourhood=(), distance_profile=0, local_shape=False, global_frame=False, "
                    "branches=False, assign_regions=False and assign_branches=False"
                )
            meshes = list(meshes)
            if len(meshes) != len(signatures):
                raise ValueError(f"got {len(signatures)} signature sets and {len(meshes)} meshes")
        rng = self._rng()
        items, chosen = [], []
        # _profiles (the evaluate module's cache): each set's per-vertex columns (distance
        # profiles over its scale, local shape, frame), as _signatures gives them
        profiles = [None] * len(signatures) if _profiles is None else list(_profiles)
        for i, (ds, y, prof) in enumerate(zip(signatures, labels, profiles)):
            self._check_signatures(ds, f"signatures[{i}]")
            y = _as_label_array(y, len(ds), f"labels[{i}]")
            idx = self._sample(y, rng)
            if idx.size == 0:
                raise ValueError(f"labels[{i}] has no labelled vertex (all are -1)")
            if steps:
                graph = _as_graph(meshes[i])
                self._check_all_vertices(ds, graph, f"signatures[{i}]")
                items.append((ds, prof, y[idx], idx, graph))
            else:
                items.append((ds.subset(idx), None if prof is None else prof[idx], y[idx], None,
                              _as_graph(meshes[i]) if why else None))
            chosen.append(ds.basepoints[idx])
        self._fit_vectors(items, rng)
        self.train_vertices_ = chosen
        if self.assign_regions:
            self._fit_region_counts([(_as_graph(m), y) for m, y in zip(meshes, labels)])
        if self.assign_branches:
            self._fit_branch_counts([(_as_graph(m), y) for m, y in zip(meshes, labels)])
        return self

    def _fit_region_counts(self, meshes_and_labels):
        """``region_counts_``: the median over training meshes of each class's region count."""
        c = self.classes_.size
        counts = [region_counts(graph, self._class_index(y), c) for graph, y in meshes_and_labels]
        self.region_counts_ = np.floor(np.median(counts, axis=0) + 0.5).astype(np.int64)

    def _class_index(self, y):
        """Each label of ``y`` as its index in ``classes_`` (-1 for unlabelled or unknown)."""
        y = np.asarray(y)
        k = np.minimum(np.searchsorted(self.classes_, y), self.classes_.size - 1)
        return np.where((y >= 0) & (self.classes_[k] == y), k, -1)

    def _branches_act(self) -> bool:
        """Whether ``assign_branches`` acts: the training meshes' branches are pure enough."""
        return bool(self.assign_branches and self.branch_purity_ >= BRANCH_PURITY)

    def _fit_branch_counts(self, meshes_and_labels):
        """``branch_counts_`` (the median over training meshes of the branches each class is
        the majority of), ``branch_purity_`` (the mean of their :func:`branch_counts`
        purities) and ``branch_layout_`` (:func:`branch_layout_model`)."""
        c = self.classes_.size
        summaries = [_branch_summary(graph, self._class_index(y), c, 0.05) for graph, y in meshes_and_labels]
        counts = [np.bincount(major[major >= 0], minlength=c) for _, _, major, _ in summaries]
        self.branch_counts_ = np.floor(np.median(counts, axis=0) + 0.5).astype(np.int64)
        self.branch_purity_ = float(np.mean([p for _, _, _, p in summaries]))
        self.branch_layout_ = _layout_model([(d, major) for _, d, major, _ in summaries], c)

    def _check_signatures(self, ds, name):
        if not isinstance(ds, DiagramSet):
            raise TypeError(f"{name} must be a DiagramSet from signatures(), got {_describe(ds)}")
        got = ds.metadata.get("normalize")
        if got is not None and got != self.normalize:
            raise ValueError(
                f"{name} was normalized with {got!r} but the segmenter has normalize={self.normalize!r}"
            )

    @staticmethod
    def _check_all_vertices(ds, graph, name):
        if len(ds) != graph.n_vertices or not np.array_equal(ds.basepoints, np.arange(graph.n_vertices)):
            raise ValueError(
                f"{name} must hold the signature of every vertex of its mesh ({graph.n_vertices}), in "
                f"vertex order, to average features over neighbourhoods; got {len(ds)} diagrams"
            )

    def _signatures(self, graph, basepoints=None, n_threads=None):
        """The normalized signatures of ``basepoints`` of ``graph`` and their per-vertex
        columns (:meth:`_columns`; None if there are none), the distance profiles read off
        the signatures' own Dijkstra runs."""
        opts = self._options()
        if n_threads is not None:
            opts["n_threads"] = n_threads
        scale = mesh_scale(graph, self.normalize)
        if not self.distance_profile:
            ds = _normalized(graph.diagrams(basepoints, **opts), scale, self.normalize)
            return ds, self._joined(None, graph, ds.basepoints, scale, opts["n_threads"])
        ds, profile = graph.diagrams_and_profiles(basepoints, self.distance_profile, weights=self._profile_weight_values(graph),
                                                  **opts)
        ds = _normalized(ds, scale, self.normalize)
        return ds, self._joined(profile / scale, graph, ds.basepoints, scale, opts["n_threads"])

    def _profile_weight_values(self, graph):
        """The distance profile's per-vertex weights under ``profile_weights`` (None: none);
        for ``"area"``, a component without area (stray vertices in no face) counts its
        vertices once each."""
        if self.profile_weights is None:
            return None
        w = graph.mesh.vertex_areas()
        comp = graph.components
        flat = np.bincount(comp, weights=w)[comp] <= 0
        w[flat] = 1.0
        return w

    def _columns(self, graph, basepoints, scale):
        """The per-vertex columns appended to the vectorized signatures of ``basepoints``
        (None for every vertex): the distance profiles divided by ``scale`` (in a
        Dijkstra run of their own), then the local shape and the frame coordinates; None
        if none is on."""
        n_threads = self._options()["n_threads"]
        profile = None
        if self.distance_profile:
            profile = graph.distance_profile(basepoints, self.distance_profile, weights=self._profile_weight_values(graph),
                                             n_threads=n_threads) / scale
        return self._joined(profile, graph, basepoints, scale, n_threads)

    def _joined(self, profile, graph, basepoints, scale, n_threads):
        """``profile`` (or None), then :func:`local_shape_features` with ``local_shape`` and
        :func:`frame_features` with ``global_frame`` of ``basepoints``, side by side (None if
        there is nothing); ``scale``: the signatures', reused when it is the diameter."""
        parts = [] if profile is None else [profile]
        if self.local_shape or self.global_frame or self.branches:
            diameter = scale if self.normalize == "diameter" else mesh_scale(graph, "diameter")
            if self.local_shape:
                parts.append(local_shape_features(graph, basepoints, scale=diameter, n_threads=n_threads))
            if self.global_frame:
                parts.append(frame_features(graph, basepoints, scale=diameter))
            if self.branches:
                parts.append(branch_features(graph, basepoints, scale=diameter))
        return np.hstack(parts) if parts else None

    def _vectors(self, ds, graph, columns=None):
        """Vectorized signatures, with the per-vertex columns of their basepoints
        (``columns``, or computed by :meth:`_columns`) when there are any."""
        X = np.asarray(self.vectorizer_.transform(ds), dtype=np.float64)
        if not self._has_columns():
            return X
        if columns is None:
            scale = ds.metadata.get("scale")
            columns = self._columns(graph, ds.basepoints,
                                    mesh_scale(graph, self.normalize) if scale is None else scale)
        return np.hstack([X, columns])

    def _features(self, ds, graph, profile=None):
        """:meth:`_vectors`, with their neighbourhood averages when ``neighbourhood``."""
        return self._neighbourhood(graph, self._vectors(ds, graph, profile), ds)

    def _frame_columns(self, n_features):
        """Column indices ``(3, k)`` of the coordinates along each frame axis in feature
        rows of width ``n_features``: the frame's 4 columns (then the branches' 7, the
        first 3 of them their tips' frame coordinates) end each block of ``_vectors``,
        which the neighbourhood averages repeat (a sign change commutes with them).
        Column 0 of the result: the vertices' own coordinates, in the first block."""
        blocks = 1 + len(self._steps())
        width = n_features // blocks
        nb = len(BRANCH_NAMES)
        ends = [-4 - nb, -nb] if self.branches else [-4]
        return np.array([[k * width + width + e + a for e in ends for k in range(blocks)] for a in range(3)])

    def _align_training_frames(self, blocks, labels):
        """Flip the frame axes of each training mesh (``blocks``: its feature rows, in
        place) so that the meshes' per-part centroids agree: from the first mesh's, each
        mesh takes the sign pattern nearest the mean of the others, until no sign
        changes. Sets ``frame_classes_``, ``frame_reference_`` (the aligned mean
        centroid of each part, ``(n_parts, 3)``) and ``frame_signs_`` (per mesh)."""
        cols = self._frame_columns(blocks[0].shape[1])
        classes = np.unique(np.concatenate(labels))
        cents = [_class_centroids(B[:, cols[:, 0]], np.searchsorted(classes, y), classes.size)
                 for B, y in zip(blocks, labels)]
        signs = [np.ones(3) for _ in cents]
        ref = cents[0]
        for _ in range(20):
            new = [_nearest_signs(c, ref) for c in cents]
            with np.errstate(invalid="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # a part absent from every mesh
                ref = np.nanmean([s * c for s, c in zip(new, cents)], axis=0)
            done = all(np.array_equal(a, b) for a, b in zip(new, signs))
            signs = new
            if done:
                break
        for B, s in zip(blocks, signs):
            flip = cols[s < 0].ravel()
            B[:, flip] = -B[:, flip]
        self.frame_classes_, self.frame_reference_ = classes, ref
        self.frame_signs_ = np.array(signs)

    def _fit_vectors(self, items, rng):
        """``items``: (signatures, their per-vertex columns or None, labels of the sample,
        sample indices or None, graph or None)."""
        y = np.concatenate([it[2] for it in items])
        sample = DiagramSet.concatenate([ds if idx is None else ds.subset(idx) for ds, _, _, idx, _ in items])
        self.vectorizer_ = default_vectorizer() if self.vectorizer is None else clone(self.vectorizer)
        self.vectorizer_.fit(sample, y)
        if self._steps():
            blocks = [self._features(ds, graph, prof)[idx] for ds, prof, _, idx, graph in items]
        elif self._has_columns():
            blocks = [self._vectors(ds, graph, prof) for ds, prof, _, _, graph in items]
        else:
            blocks = [np.asarray(self.vectorizer_.transform(sample), dtype=np.float64)]
        if self.align_frame:
            self._align_training_frames(blocks, [it[2] for it in items])
        X = np.vstack(blocks)
        if self.classifier is None:
            clf = ExtraTreesClassifier(n_estimators=300, n_jobs=as_n_threads(self.n_jobs, "n_jobs"),
                                       random_state=int(rng.integers(2**31)))
        else:
            clf = clone(self.classifier)
        fit_params = {}
        if self.balance == "weight":
            if not has_fit_parameter(clf, "sample_weight"):
                raise ValueError(
                    f"balance='weight' needs a classifier whose fit takes sample_weight; "
                    f"{type(clf).__name__} does not (use balance='sample')"
                )
            from sklearn.utils.class_weight import compute_sample_weight

            fit_params["sample_weight"] = compute_sample_weight("balanced", y)
        clf.fit(X, y, **fit_params)
        self.classifier_ = clf
        self.classes_ = np.asarray(clf.classes_)
        self.n_features_ = X.shape[1]

    # -- prediction ------------------------------------------------------------------------
    def predict_proba(self, mesh):
        """Smoothed class probabilities of every vertex, ``(n_vertices, n_classes)``.

        A list of meshes gives a list of arrays.
        """
        check_is_fitted(self, "classifier_")
        if isinstance(mesh, list):
            return [self.predict_proba(m) for m in mesh]
        graph = _as_graph(mesh)
        return self._proba(*self._signatures(graph), graph)

    def predict_proba_signatures(self, signatures, mesh=None):
        """Class probabilities from precomputed signatures of one mesh.

        Smoothing and island removal (``min_island``) are applied when
        ``mesh`` is given (its graph or the mesh); ``signatures`` must then
        have one diagram per vertex, in vertex order. With ``neighbourhood``
        the mesh and all-vertex signatures are required.
        """
        check_is_fitted(self, "classifier_")
        self._check_signatures(signatures, "signatures")
        return self._proba(signatures, None, mesh)

    def _proba(self, signatures, profile, mesh):
        """:meth:`predict_proba_signatures`, with the signatures' per-vertex columns
        (:meth:`_columns`) if known."""
        why = self._needs_mesh()
        if why:
            if mesh is None:
                raise ValueError(f"{why}: pass the mesh, predict_proba_signatures(signatures, mesh)")
            graph = _as_graph(mesh)
            if self._steps():
                self._check_all_vertices(signatures, graph, "signatures")
            X = self._features(signatures, graph, profile)
        else:
            X = np.asarray(self.vectorizer_.transform(signatures), dtype=np.float64)
        P = self._probabilities(X)
        method = "none" if self.smoothing is None else self.smoothing
        if mesh is None or (method == "none" and not self.min_island and not self.assign_regions
                            and not self.face_vote and not self.assign_branches):
            return P
        graph = _as_graph(mesh)
        if len(signatures) != graph.n_vertices or not np.array_equal(
            signatures.basepoints, np.arange(graph.n_vertices)
        ):
            raise ValueError("smoothing and island removal need the signatures of every vertex, in vertex "
                             "order (or smoothing='none', min_island=0)")
        return self._postprocess(graph, P)

    def _probabilities(self, X):
        """The classifier's probabilities for feature rows ``X`` (checked against the fit);
        with ``align_frame``, after flipping the frame axes of ``X`` towards the training
        meshes' (:meth:`_aligned_probabilities`)."""
        if X.shape[1] != self.n_features_:
            raise ValueError(f"the vectorizer gave {X.shape[1]} features, the classifier was fit on {self.n_features_}")
        P = np.asarray(self.classifier_.predict_proba(X), dtype=np.float64)
        if self.align_frame and len(X):
            P = self._aligned_probabilities(X, P)
        return P

    def _aligned_probabilities(self, X, P):
        """Predict, take the centroid of each predicted part in the frame coordinates,
        flip the axes whose sign pattern brings them nearest the training meshes'
        (``frame_reference_``), predict again; until no axis flips (at most 4 rounds,
        stopping if a pattern comes back)."""
        cols = self._frame_columns(X.shape[1])
        ref = self.frame_reference_[np.searchsorted(self.frame_classes_, self.classes_)]
        total, seen = np.ones(3), {(1.0, 1.0, 1.0)}
        for _ in range(4):
            cent = _class_centroids(X[:, cols[:, 0]], P.argmax(axis=1), self.classes_.size)
            s = _nearest_signs(cent, ref)
            total = total * s
            if (s > 0).all() or tuple(total) in seen:
                break
            seen.add(tuple(total))
            X = X.copy()
            flip = cols[s < 0].ravel()
            X[:, flip] = -X[:, flip]
            P = np.asarray(self.classifier_.predict_proba(X), dtype=np.float64)
        return P

    def _postprocess(self, graph, P):
        """Every vertex's probabilities ``P``, with ``assign_branches`` (where it acts) one label
        per branch mixed in, smoothed over the mesh; then small label islands (``min_island``),
        with ``assign_regions`` whole regions, where the branch assignment acts the regions of a
        branch's label detached from its branch (:func:`attach_branch_parts`), and with
        ``face_vote`` the vertices through their faces relabelled, each by swapping the two
        labels' probabilities, so that the label stays the argmax."""
        method = "none" if self.smoothing is None else self.smoothing
        branches = self._branches_act()
        if branches:
            # each branch's assigned label becomes its argmax before smoothing
            lab, branch, own = _branch_assignment(graph, _as_proba(P, graph.n_vertices), self.branch_counts_,
                                                  self.branch_layout_, self.branch_layout, 2.0, 0.05)
            P = 0.5 * P
            P[np.arange(len(P)), lab] += 0.5
        Q = smooth_probabilities(graph, P, method=method, n_iter=self.smoothing_iter,
                                 strength=self.smoothing_strength, crease=self.smoothing_crease)
        relabel = []
        if self.min_island:
            relabel.append(lambda lab: remove_islands(graph, lab, self.min_island))
        if self.assign_regions:
            relabel.append(lambda lab: assign_regions(graph, Q, self.region_counts_))
        if branches:  # a patch of a finger's label away from that finger
            relabel.append(lambda lab: attach_branch_parts(graph, lab, branch, own))
        if self.face_vote:
            relabel.append(lambda lab: face_vote(graph, Q))
        for step in relabel:
            old = Q.argmax(axis=1)
            new = step(old)
            rows = np.flatnonzero(new != old)
            a, b = Q[rows, old[rows]], Q[rows, new[rows]]
            Q[rows, old[rows]], Q[rows, new[rows]] = b, a
        return Q

    def predict(self, mesh):
        """Part label of every vertex (a list of arrays for a list of meshes)."""
        P = self.predict_proba(mesh)
        if isinstance(P, list):
            return [self.classes_[p.argmax(axis=1)] for p in P]
        return self.classes_[P.argmax(axis=1)]

    def predict_signatures(self, signatures, mesh=None):
        """Labels from precomputed signatures (see :meth:`predict_proba_signatures`)."""
        return self.classes_[self.predict_proba_signatures(signatures, mesh).argmax(axis=1)]

    def score(self, meshes, labels=None, sample_weight=None):
        """Mean over ``meshes`` of the per-vertex accuracy (vertices labelled ``-1`` ignored)."""
        meshes, labels = self._meshes_and_labels(meshes, labels)
        scores = []
        for i, (m, y) in enumerate(zip(meshes, labels)):
            pred = self.predict(m)
            y = _as_label_array(y, pred.size, f"labels[{i}]")
            keep = y >= 0
            scores.append(float((pred[keep] == y[keep]).mean()) if keep.any() else np.nan)
        return float(np.nanmean(scores))
