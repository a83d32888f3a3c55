"""Metrics for mesh segmentation: labels against the truth, and the benchmark's
comparisons of two segmentations.

Labels against the truth (per-part scores):

* :func:`vertex_accuracy`: the fraction of (labelled) vertices predicted right;
* :func:`face_accuracy`: the predicted vertex labels are turned into face
  labels (:func:`~geodesic_tda.datasets.vertex_to_face_labels`) and compared
  with the true face labels, each face weighted by its area;
* :func:`confusion`: the per-part confusion matrix (rows: truth, columns:
  prediction).

Two segmentations of one mesh compared as partitions of its faces, the four
metrics of Chen, Golovinskiy and Funkhouser, "A Benchmark for 3D Mesh
Segmentation" (SIGGRAPH 2009), computed as the benchmark's evaluation program
(``segEval``) computes them:

* :func:`rand_index_error`: ``1 - RI``, over pairs of faces (face counts);
* :func:`hamming_distance`: the Hamming distance and its missing and false
  alarm rates (face areas);
* :func:`consistency_errors`: GCE and LCE, after Martin et al. 2001 (face counts);
* :func:`cut_discrepancy`: mean geodesic distance between the two
  segmentations' cut vertices, over the mesh's average radius;
* :func:`segmentation_scores`: all of them at once.

Label values only name the parts: these metrics compare partitions. The
benchmark first splits every label into its connected pieces (its
``segPreprocess`` gives each disconnected part of a segment its own number),
so by default a *segment* is a connected set of faces, across shared edges,
with one label (:func:`connected_segments`); ``connected=False`` takes each
label value as one segment instead.

Examples
--------
>>> import numpy as np
>>> from geodesic_tda.evaluate import confusion, vertex_accuracy
>>> vertex_accuracy([0, 1, 1, -1], [0, 1, 0, 0])   # -1: not scored
0.6666666666666666
>>> confusion([0, 1, 1], [0, 1, 0], n_labels=2)
array([[1, 0],
       [1, 1]])
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass
from typing import Any, NamedTuple

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from .._validation import as_int_labels
from .._validation import describe as _describe
from ..datasets import vertex_to_face_labels
from ..mesh import Mesh, as_mesh
from ..persistence import MeshGraph, SeveralComponentsWarning

__all__ = [
    "vertex_accuracy",
    "face_accuracy",
    "confusion",
    "connected_segments",
    "rand_index_error",
    "HammingDistance",
    "hamming_distance",
    "ConsistencyErrors",
    "consistency_errors",
    "cut_discrepancy",
    "SegmentationScores",
    "segmentation_scores",
]


def _pair(y_true, y_pred):
    t = as_int_labels(y_true, "y_true")
    p = as_int_labels(y_pred, "y_pred")
    if t.shape != p.shape:
        raise ValueError(f"y_true and y_pred must have the same length, got {t.size} and {p.size}")
    return t, p


# ---------------------------------------------------------------------------------------------
# labels against the truth
# ---------------------------------------------------------------------------------------------
def vertex_accuracy(y_true: Any, y_pred: Any, mask: Any = None) -> float:
    """Fraction of vertices whose predicted label is right.

    Vertices with a true label of ``-1`` are not scored, nor those outside
    ``mask`` (boolean, or vertex indices) when it is given. ``nan`` if no
    vertex is scored.
    """
    t, p = _pair(y_true, y_pred)
    keep = t >= 0
    if mask is not None:
        m = np.asarray(mask)
        sel = np.zeros(t.size, dtype=bool)
        if m.dtype == np.bool_:
            if m.shape != t.shape:
                raise ValueError(f"mask must have shape {t.shape}, got {m.shape}")
            sel = m
        else:
            sel[as_int_labels(m, "mask")] = True
        keep &= sel
    return float((t[keep] == p[keep]).mean()) if keep.any() else float("nan")


def face_accuracy(mesh: Any, face_labels: Any, vertex_pred: Any, mask: Any = None) -> float:
    """Area-weighted fraction of faces whose label is right.

    The predicted per-vertex labels become per-face labels by majority of
    the three vertices (:func:`~geodesic_tda.datasets.vertex_to_face_labels`);
    each face counts with its area. Faces labelled ``-1`` are not scored, nor
    faces outside ``mask`` (boolean over faces) when given.
    """
    m = as_mesh(mesh)
    t = as_int_labels(face_labels, "face_labels")
    if t.size != m.n_faces:
        raise ValueError(f"face_labels must have one label per face ({m.n_faces}), got {t.size}")
    p = as_int_labels(vertex_pred, "vertex_pred")
    if p.size != m.n_vertices:
        raise ValueError(f"vertex_pred must have one label per vertex ({m.n_vertices}), got {p.size}")
    fp = vertex_to_face_labels(m, p)
    w = m.face_areas()
    keep = t >= 0
    if mask is not None:
        mk = np.asarray(mask, dtype=bool)
        if mk.shape != t.shape:
            raise ValueError(f"mask must have one value per face ({t.size}), got shape {mk.shape}")
        keep &= mk
    total = w[keep].sum()
    return float(w[keep & (fp == t)].sum() / total) if total > 0 else float("nan")


def confusion(y_true: Any, y_pred: Any, n_labels: int | None = None) -> np.ndarray:
    """``(n_labels, n_labels)`` counts: row = true part, column = predicted part.

    Vertices with a true label ``-1`` are left out. ``n_labels`` defaults to
    one more than the largest label of either array.
    """
    t, p = _pair(y_true, y_pred)
    keep = t >= 0
    t, p = t[keep], p[keep]
    top = int(max(t.max(initial=-1), p.max(initial=-1))) + 1
    if n_labels is None:
        n_labels = max(top, 1)
    elif top > n_labels:
        raise ValueError(f"labels go up to {top - 1} but n_labels is {n_labels}")
    if p.size and p.min() < 0:
        raise ValueError(f"y_pred must be labels >= 0, got {int(p.min())}")
    return np.bincount(t * n_labels + p, minlength=n_labels * n_labels).reshape(n_labels, n_labels)


# ---------------------------------------------------------------------------------------------
# the benchmark's metrics: inputs
# ---------------------------------------------------------------------------------------------
def _mesh(mesh: Any) -> Mesh:
    return as_mesh(mesh, name="mesh")


def _face_labels(x: Any, m: Mesh, name: str) -> np.ndarray:
    """``x`` as int64 labels >= 0, one per face of ``m``."""
    if isinstance(x, (str, bytes)) or x is None:
        raise TypeError(f"{name} must be an array of integer labels, one per face, got {_describe(x)}")
    arr = np.asarray(x)
    if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(f"{name} must be integer labels (one per face), got {_describe(arr)}")
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D (one label per face), got shape {arr.shape}")
    if arr.size != m.n_faces:
        raise ValueError(
            f"{name} must have one label per face of the mesh ({m.n_faces} faces), got "
            f"{arr.size} labels (labels of another mesh, or per-vertex labels? "
            "geodesic_tda.datasets.vertex_to_face_labels turns vertex labels into face labels)"
        )
    if np.issubdtype(arr.dtype, np.unsignedinteger) and arr.size and arr.max() > np.iinfo(np.int64).max:
        raise ValueError(f"{name} holds labels too large for int64")
    arr = arr.astype(np.int64)
    if arr.size and arr.min() < 0:
        bad = int(np.count_nonzero(arr < 0))
        raise ValueError(
            f"{name} must be labels >= 0, got {int(arr.min())} on {bad} face(s): these metrics "
            "compare partitions of every face, so every face needs a label"
        )
    return arr


def _as_bool(value: Any, name: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {_describe(value)}")
    return bool(value)


class _Sides:
    """The sides of every face as undirected vertex pairs, sorted by edge and then by
    label: ``key`` (edge id ``lo * n + hi``), ``face`` (the face of each side). Sides
    with a repeated vertex (of a degenerate face) are left out."""

    def __init__(self, m: Mesh):
        f = m.faces
        a = f.ravel()
        b = f[:, [1, 2, 0]].ravel()
        face = np.repeat(np.arange(m.n_faces, dtype=np.int64), 3)
        keep = a != b
        a, b, face = a[keep], b[keep], face[keep]
        self.lo = np.minimum(a, b)
        self.hi = np.maximum(a, b)
        self.key = self.lo * np.int64(m.n_vertices) + self.hi
        self.face = face
        self.n_faces = m.n_faces

    def sorted_by(self, labels: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(order, key, label) of the sides sorted by edge, then by the label of their face."""
        lab = labels[self.face]
        order = np.lexsort((lab, self.key))
        return order, self.key[order], lab[order]

    def segments(self, labels: np.ndarray) -> np.ndarray:
        """Connected segments (see :func:`connected_segments`)."""
        order, key, lab = self.sorted_by(labels)
        face = self.face[order]
        join = (key[1:] == key[:-1]) & (lab[1:] == lab[:-1])
        i, j = face[:-1][join], face[1:][join]
        n = self.n_faces
        graph = coo_matrix((np.ones(i.size, dtype=np.int8), (i, j)), shape=(n, n))
        _, comp = connected_components(graph, directed=False)
        return _first_seen(comp.astype(np.int64))

    def cut_vertices(self, labels: np.ndarray) -> np.ndarray:
        """Vertices of the cut edges: edges whose faces do not all have one label."""
        order, key, lab = self.sorted_by(labels)
        if key.size == 0:
            return np.zeros(0, dtype=np.int64)
        start = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
        end = np.r_[start[1:], key.size] - 1
        cut = lab[start] != lab[end]
        o = order[start[cut]]
        return np.unique(np.concatenate([self.lo[o], self.hi[o]]))


def _first_seen(ids: np.ndarray) -> np.ndarray:
    """``ids`` renumbered 0, 1, ... in the order their values first appear."""
    uniq, first, inverse = np.unique(ids, return_index=True, return_inverse=True)
    rank = np.empty(uniq.size, dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(uniq.size)
    return rank[inverse.ravel()]


def _partition(sides: _Sides, labels: np.ndarray, connected: bool) -> np.ndarray:
    return sides.segments(labels) if connected else _first_seen(labels)


class _Table:
    """The contingency table of two partitions (segment ids ``0..k-1`` per face),
    stored by its non-empty cells: ``row``, ``col``, ``count`` (faces), ``area``; the
    segment sizes ``a`` (first partition) and ``b`` (second)."""

    def __init__(self, s1: np.ndarray, s2: np.ndarray, areas: np.ndarray | None = None):
        k2 = int(s2.max()) + 1
        cell, inverse, count = np.unique(s1 * k2 + s2, return_inverse=True, return_counts=True)
        inverse = inverse.ravel()
        self.row, self.col = cell // k2, cell % k2
        self.count = count.astype(np.int64)
        self.a = np.bincount(s1).astype(np.int64)
        self.b = np.bincount(s2).astype(np.int64)
        self.n = int(s1.size)
        self.area = None if areas is None else np.bincount(inverse, weights=areas, minlength=cell.size)


def _pairs(x: np.ndarray) -> int:
    x = x.astype(np.int64)
    return int((x * (x - 1) // 2).sum())


def _rand_error(t: _Table) -> float:
    if t.n < 2:
        return 0.0
    disagree = _pairs(t.a) + _pairs(t.b) - 2 * _pairs(t.count)
    return disagree / (t.n * (t.n - 1) / 2)


def _hamming(t: _Table) -> HammingDistance:
    total_area = float(t.area.sum())  # over the cells, so that identical partitions give 0 exactly
    if not total_area > 0:
        raise ValueError("the mesh has zero area: the Hamming distance weighs faces by area")
    best_for_truth = np.zeros(t.a.size)  # rows: the truth's segments
    best_for_pred = np.zeros(t.b.size)
    np.maximum.at(best_for_truth, t.row, t.area)
    np.maximum.at(best_for_pred, t.col, t.area)
    missing = max(total_area - float(best_for_truth.sum()), 0.0) / total_area
    false_alarm = max(total_area - float(best_for_pred.sum()), 0.0) / total_area
    return HammingDistance((missing + false_alarm) / 2, missing, false_alarm)


def _consistency(t: _Table) -> ConsistencyErrors:
    n = t.count.astype(np.float64)
    e12 = 1.0 - n / t.a[t.row]  # |R(S1, f) \ R(S2, f)| / |R(S1, f)| for the faces of the cell
    e21 = 1.0 - n / t.b[t.col]
    gce = min(float((n * e12).sum()), float((n * e21).sum())) / t.n
    lce = float((n * np.minimum(e12, e21)).sum()) / t.n
    return ConsistencyErrors(gce, lce)


def _average_radius(m: Mesh) -> float:
    areas = m.face_areas()
    total = areas.sum()
    if not total > 0:
        raise ValueError("the mesh has zero area: the cut discrepancy is normalized by its average radius")
    centroids = m.vertices[m.faces].mean(axis=1)
    center = (centroids * areas[:, None]).sum(axis=0) / total
    return float((np.linalg.norm(centroids - center, axis=1) * areas).sum() / total)


def _graph(mesh: Any, m: Mesh) -> MeshGraph:
    if isinstance(mesh, MeshGraph):
        return mesh
    with warnings.catch_warnings():  # cut points in other components are handled below
        warnings.simplefilter("ignore", SeveralComponentsWarning)
        return MeshGraph(m)


def _cut_discrepancy(graph: MeshGraph, m: Mesh, sides: _Sides, truth: np.ndarray, pred: np.ndarray) -> float:
    c1 = sides.cut_vertices(truth)
    c2 = sides.cut_vertices(pred)
    if c1.size == 0 and c2.size == 0:
        return 0.0
    if c1.size == 0 or c2.size == 0:
        return float("nan")
    adjacency = graph.to_scipy()
    d1 = dijkstra(adjacency, directed=True, indices=c1, min_only=True)  # distance to the truth's cuts
    d2 = dijkstra(adjacency, directed=True, indices=c2, min_only=True)
    mean = (d1[c2].sum() + d2[c1].sum()) / (c1.size + c2.size)
    return float(mean / _average_radius(m))


class _Inputs:
    """Mesh, labels and derived structures shared by the metrics of one comparison."""

    def __init__(self, mesh: Any, truth_faces: Any, predicted_faces: Any, connected: Any = True):
        self.source = mesh
        self.mesh = _mesh(mesh)
        self.truth = _face_labels(truth_faces, self.mesh, "truth_faces")
        self.pred = _face_labels(predicted_faces, self.mesh, "predicted_faces")
        self.connected = _as_bool(connected, "connected")
        self.sides = _Sides(self.mesh)
        self.s_truth = _partition(self.sides, self.truth, self.connected)
        self.s_pred = _partition(self.sides, self.pred, self.connected)

    def table(self, weighted: bool = False) -> _Table:
        return _Table(self.s_truth, self.s_pred, self.mesh.face_areas() if weighted else None)


# ---------------------------------------------------------------------------------------------
# the benchmark's metrics
# ---------------------------------------------------------------------------------------------
def connected_segments(mesh: Any, face_labels: Any) -> np.ndarray:
    """The segment of each face: connected sets of faces with one label.

    Two faces are connected when they share an edge and have the same label;
    each connected set is one segment, so a label on two separate pieces of the
    surface (two legs labelled ``leg``) makes two segments. This is how the
    benchmark's ``segPreprocess`` renumbers a segmentation before it is scored.
    Faces with a repeated vertex connect through their distinct edges only.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    face_labels : array_like of int, shape (m,)
        One label ``>= 0`` per face.

    Returns
    -------
    ndarray of int64, shape (m,)
        Segment ids ``0..k-1``, numbered in the order of their first face.

    Examples
    --------
    >>> from geodesic_tda.evaluate import connected_segments
    >>> v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 0, 0], [6, 0, 0], [5, 1, 0]]
    >>> f = [[0, 1, 2], [3, 4, 5]]          # two separate triangles
    >>> connected_segments((v, f), [7, 7]).tolist()
    [0, 1]
    """
    m = _mesh(mesh)
    labels = _face_labels(face_labels, m, "face_labels")
    return _Sides(m).segments(labels)


def rand_index_error(mesh: Any, truth_faces: Any, predicted_faces: Any, *,
                     connected: bool = True) -> float:
    """The benchmark's Rand Index, reported as the error ``1 - RI``.

    The fraction of pairs of faces on which the two segmentations disagree: in
    one segment in one segmentation, in two segments in the other. Faces are
    counted, not weighted by area (as the benchmark's ``segEval`` counts them).
    From the contingency table ``n_ij`` of the segments (``a_i``, ``b_j`` its
    row and column sums, ``N`` faces)::

        1 - RI = (sum C(a_i, 2) + sum C(b_j, 2) - 2 sum C(n_ij, 2)) / C(N, 2)

    Symmetric in its two segmentations; 0 for identical ones. (``segEval``
    divides by ``N / 2 * floor((N - 1) / 2)`` in integer arithmetic, which for an
    even ``N`` is larger than the exact value by a factor ``(N - 1) / (N - 2)``.)

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    truth_faces, predicted_faces : array_like of int, shape (m,)
        One label ``>= 0`` per face (a PSB label file is per face;
        :func:`~geodesic_tda.datasets.vertex_to_face_labels` turns predicted
        vertex labels into face labels).
    connected : bool, default True
        Segments are connected sets of faces with one label
        (:func:`connected_segments`, as the benchmark); False: each label
        value is one segment.

    Returns
    -------
    float in [0, 1]

    Examples
    --------
    >>> from geodesic_tda.evaluate import rand_index_error
    >>> tetrahedron = ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
    ...                [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
    >>> rand_index_error(tetrahedron, [0, 0, 1, 1], [0, 1, 1, 1])  # 3 of the 6 pairs
    0.5
    """
    return _rand_error(_Inputs(mesh, truth_faces, predicted_faces, connected).table())


class HammingDistance(NamedTuple):
    """The benchmark's Hamming distance of a predicted segmentation to the truth.

    Attributes
    ----------
    distance : float
        ``(missing_rate + false_alarm_rate) / 2``.
    missing_rate : float
        ``Rm``: the area of each true segment outside the predicted segment that
        overlaps it most, summed, over the mesh's area.
    false_alarm_rate : float
        ``Rf``: the same with the roles swapped (each predicted segment against
        the true segment that overlaps it most).
    """

    distance: float
    missing_rate: float
    false_alarm_rate: float


def hamming_distance(mesh: Any, truth_faces: Any, predicted_faces: Any, *,
                     connected: bool = True) -> HammingDistance:
    """The benchmark's Hamming distance (Huang and Dom 1995), with ``Rm`` and ``Rf``.

    The directional Hamming distance ``D_H(S1 => S2)`` sums, over the segments
    ``R`` of ``S2``, the area of ``R`` outside the segment of ``S1`` that
    overlaps ``R`` most. With ``S2`` the truth, the missing rate is
    ``Rm = D_H(pred => truth) / area``, the false alarm rate
    ``Rf = D_H(truth => pred) / area``, and the distance their mean. Faces are
    weighted by area (as ``segEval`` weighs them). Swapping the two
    segmentations swaps ``Rm`` and ``Rf``; a prediction of one segment has
    ``Rm = 0`` and ``Rf`` one minus the largest true segment's share of the area.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    truth_faces, predicted_faces : array_like of int, shape (m,)
        One label ``>= 0`` per face.
    connected : bool, default True
        Segments are connected sets of faces with one label (the benchmark);
        False: each label value is one segment.

    Returns
    -------
    HammingDistance
        ``(distance, missing_rate, false_alarm_rate)``, each in [0, 1].

    Examples
    --------
    >>> from geodesic_tda.evaluate import hamming_distance
    >>> square = ([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> hamming_distance(square, [0, 1], [0, 0])     # two halves of equal area, one segment
    HammingDistance(distance=0.25, missing_rate=0.0, false_alarm_rate=0.5)
    """
    x = _Inputs(mesh, truth_faces, predicted_faces, connected)
    return _hamming(x.table(weighted=True))


class ConsistencyErrors(NamedTuple):
    """Global and local consistency errors (Martin et al. 2001), each in [0, 1]."""

    gce: float
    lce: float


def consistency_errors(mesh: Any, truth_faces: Any, predicted_faces: Any, *,
                       connected: bool = True) -> ConsistencyErrors:
    """The benchmark's global and local consistency errors, GCE and LCE.

    With ``R(S, f)`` the segment of ``S`` holding face ``f``, the local
    refinement error is ``E(S1, S2, f) = |R(S1, f) \\ R(S2, f)| / |R(S1, f)|``
    and, over the ``N`` faces::

        GCE = min(sum_f E(S1, S2, f), sum_f E(S2, S1, f)) / N
        LCE = sum_f min(E(S1, S2, f), E(S2, S1, f)) / N

    Faces are counted, not weighted by area: these are the GCE and LCE that
    ``segEval`` writes first and the paper reports (it also writes "area"
    variants). Symmetric; 0 when one segmentation refines the other (one
    segment, or every face its own segment, included), and ``LCE <= GCE``.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    truth_faces, predicted_faces : array_like of int, shape (m,)
        One label ``>= 0`` per face.
    connected : bool, default True
        Segments are connected sets of faces with one label (the benchmark);
        False: each label value is one segment.

    Returns
    -------
    ConsistencyErrors
        ``(gce, lce)``.

    Examples
    --------
    >>> from geodesic_tda.evaluate import consistency_errors
    >>> tetrahedron = ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
    ...                [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
    >>> consistency_errors(tetrahedron, [0, 0, 1, 1], [0, 0, 0, 1])
    ConsistencyErrors(gce=0.25, lce=0.125)
    """
    return _consistency(_Inputs(mesh, truth_faces, predicted_faces, connected).table())


def cut_discrepancy(mesh: Any, truth_faces: Any, predicted_faces: Any) -> float:
    """The benchmark's cut discrepancy: how far apart the two segmentations' cuts lie.

    A cut edge is an edge whose faces do not all have one label (a boundary
    edge is no cut); the cut vertices ``C1``, ``C2`` are the ends of the cut
    edges of each segmentation. ``d(v, C)`` is the geodesic distance from
    ``v`` to the nearest vertex of ``C``, along mesh edges (Dijkstra with
    Euclidean edge lengths, as ``segEval``). As ``segEval`` computes it, the
    score pools both directions into one mean, over the average radius ``r``::

        CD = (sum_{v in C2} d(v, C1) + sum_{v in C1} d(v, C2)) / (|C1| + |C2|) / r

    (the paper's formula sums the two directional means instead: exactly
    twice this when both cuts have as many vertices). ``r`` is the mean
    distance from a point of the surface to the surface's centroid: face
    centroids to the area-weighted centroid, each face weighted by its area.
    The distances come from one multi-source Dijkstra per segmentation
    (``scipy.sparse.csgraph.dijkstra`` with ``min_only=True``) on the engine's
    edge graph (:class:`~geodesic_tda.MeshGraph`): ``MeshGraph.distances``
    would return a row per cut vertex, thousands of rows on a large mesh.

    Symmetric; 0 for identical cuts, and 0 when neither segmentation has a cut.
    ``nan`` when exactly one has none (``segEval`` writes no score then);
    ``inf`` when a cut vertex has no path to any cut of the other segmentation
    (a mesh component cut in one segmentation only).

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
        A :class:`~geodesic_tda.MeshGraph` is reused as it is.
    truth_faces, predicted_faces : array_like of int, shape (m,)
        One label ``>= 0`` per face. Cuts are the same whether segments are
        labels or their connected pieces.

    Returns
    -------
    float >= 0

    Examples
    --------
    >>> from geodesic_tda.evaluate import cut_discrepancy
    >>> square = ([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    >>> cut_discrepancy(square, [0, 1], [0, 1])
    0.0
    """
    x = _Inputs(mesh, truth_faces, predicted_faces, connected=False)
    return _cut_discrepancy(_graph(mesh, x.mesh), x.mesh, x.sides, x.truth, x.pred)


@dataclass(frozen=True)
class SegmentationScores:
    """The benchmark's metrics of one predicted segmentation against the truth.

    Attributes
    ----------
    rand_index_error : float
        ``1 - RI`` (:func:`rand_index_error`).
    hamming_distance, missing_rate, false_alarm_rate : float
        :func:`hamming_distance`.
    gce, lce : float
        :func:`consistency_errors`.
    cut_discrepancy : float
        :func:`cut_discrepancy`.
    n_truth_segments, n_predicted_segments : int
        Segments compared in each segmentation.
    """

    rand_index_error: float
    hamming_distance: float
    missing_rate: float
    false_alarm_rate: float
    gce: float
    lce: float
    cut_discrepancy: float
    n_truth_segments: int
    n_predicted_segments: int

    def as_dict(self) -> dict:
        """The scores as a JSON-ready dict."""
        return asdict(self)


def segmentation_scores(mesh: Any, truth_faces: Any, predicted_faces: Any, *,
                        connected: bool = True) -> SegmentationScores:
    """All of the benchmark's metrics of ``predicted_faces`` against ``truth_faces``.

    The same values as :func:`rand_index_error`, :func:`hamming_distance`,
    :func:`consistency_errors` and :func:`cut_discrepancy`, sharing the
    segments, the contingency table and the edge graph.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    truth_faces, predicted_faces : array_like of int, shape (m,)
        One label ``>= 0`` per face.
    connected : bool, default True
        Segments are connected sets of faces with one label (the benchmark);
        False: each label value is one segment.

    Returns
    -------
    SegmentationScores

    Examples
    --------
    >>> from geodesic_tda.evaluate import segmentation_scores
    >>> tetrahedron = ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
    ...                [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
    >>> s = segmentation_scores(tetrahedron, [0, 0, 1, 1], [0, 0, 1, 1])
    >>> s.rand_index_error, s.hamming_distance, s.gce, s.cut_discrepancy
    (0.0, 0.0, 0.0, 0.0)
    """
    x = _Inputs(mesh, truth_faces, predicted_faces, connected)
    counts = x.table()
    weighted = x.table(weighted=True)
    hd = _hamming(weighted)
    ce = _consistency(counts)
    cd = _cut_discrepancy(_graph(mesh, x.mesh), x.mesh, x.sides, x.truth, x.pred)
    return SegmentationScores(
        rand_index_error=_rand_error(counts),
        hamming_distance=hd.distance,
        missing_rate=hd.missing_rate,
        false_alarm_rate=hd.false_alarm_rate,
        gce=ce.gce,
        lce=ce.lce,
        cut_discrepancy=cd,
        n_truth_segments=int(counts.a.size),
        n_predicted_segments=int(counts.b.size),
    )
