"""Protocols for mesh segmentation.

The metrics (:func:`vertex_accuracy`, :func:`face_accuracy`, :func:`confusion`
and the benchmark's) live in :mod:`.metrics`.

Protocols run a :class:`~geodesic_tda.segmentation.VertexSegmenter` over
:class:`~geodesic_tda.datasets.LabeledMesh` lists:

* :func:`within_mesh`: train on a random fraction of one mesh's vertices,
  test on the rest, for each mesh;
* :func:`across_meshes`: train on some meshes, test on others;
* :func:`leave_one_mesh_out`: for each mesh, train on all the others.

Each computes every mesh's signatures (all vertices), and the per-vertex columns
the segmenter adds (distance profiles, local shape, frame), once, and reuses them for
training and testing. The result, :class:`ProtocolResult`, holds one
:class:`MeshScore` per tested mesh; :func:`format_table` prints it.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from sklearn.base import clone

from .._validation import as_int_labels, as_rng
from .._validation import describe as _describe
from ..cache import DiagramCache, cache_key, mesh_hash
from ..datasets.labels import LabeledMesh, vertex_to_face_labels
from ..diagrams import DiagramSet
from ..geometry.scale import mesh_scale
from ..normalization import normalized
from ..persistence import MeshGraph, as_graph
from ..segmentation import PreparedMesh, VertexSegmenter
from .metrics import confusion, face_accuracy, segmentation_scores, vertex_accuracy

__all__ = [
    "MeshScore",
    "ProtocolResult",
    "score_mesh",
    "prepare_cached",
    "within_mesh",
    "across_meshes",
    "leave_one_mesh_out",
    "format_table",
]




# ---------------------------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------------------------
@dataclass
class MeshScore:
    """The scores of one tested mesh.

    Attributes
    ----------
    mesh : str
        The mesh's id (or index).
    n_vertices, n_test : int
        Vertices of the mesh; vertices scored.
    vertex_accuracy, face_accuracy : float
        Per-vertex accuracy on the test vertices; area-weighted per-face
        accuracy (the faces of the test vertices for within-mesh).
    confusion : ndarray
        Per-part confusion matrix of the test vertices.
    times : dict
        Seconds: ``signatures`` (all vertices of the mesh), ``fit``, ``predict``.
    segmentation : dict
        The benchmark's metrics of the predicted segmentation against the truth, over every
        face of the mesh (:func:`~geodesic_tda.evaluate.segmentation_scores`: Rand Index
        error, Hamming distance, consistency errors, cut discrepancy); empty where the truth
        leaves faces unlabelled.
    """

    mesh: str
    n_vertices: int
    n_test: int
    vertex_accuracy: float
    face_accuracy: float
    confusion: np.ndarray
    times: dict = field(default_factory=dict)
    segmentation: dict = field(default_factory=dict)

    @property
    def rand_index_error(self) -> float:
        """``1 - RI`` of the whole mesh's predicted segmentation (NaN if not scored)."""
        return float(self.segmentation.get("rand_index_error", np.nan))

    def as_dict(self) -> dict:
        d = dict(self.__dict__)
        d["confusion"] = self.confusion.tolist()
        return d


@dataclass
class ProtocolResult:
    """The scores of a protocol: one :class:`MeshScore` per tested mesh.

    ``mean``/``min`` of the per-vertex accuracy, ``mean_face``;
    ``confusion`` is the sum over meshes; ``as_dict()`` is JSON-ready.
    """

    protocol: str
    category: str
    part_names: tuple
    scores: list
    settings: dict = field(default_factory=dict)

    @property
    def mean(self) -> float:
        return float(np.mean([s.vertex_accuracy for s in self.scores]))

    @property
    def min(self) -> float:
        return float(np.min([s.vertex_accuracy for s in self.scores]))

    @property
    def mean_face(self) -> float:
        return float(np.mean([s.face_accuracy for s in self.scores]))

    @property
    def mean_rand_index_error(self) -> float:
        return float(np.mean([s.rand_index_error for s in self.scores]))

    @property
    def confusion(self) -> np.ndarray:
        return np.sum([s.confusion for s in self.scores], axis=0)

    def as_dict(self) -> dict:
        return {
            "protocol": self.protocol,
            "category": self.category,
            "part_names": list(self.part_names),
            "settings": self.settings,
            "mean_vertex_accuracy": self.mean,
            "min_vertex_accuracy": self.min,
            "mean_face_accuracy": self.mean_face,
            "mean_rand_index_error": self.mean_rand_index_error,
            "confusion": self.confusion.tolist(),
            "meshes": [s.as_dict() for s in self.scores],
        }


# ---------------------------------------------------------------------------------------------
# protocols
# ---------------------------------------------------------------------------------------------
def _as_labeled(meshes: Any, name: str = "meshes") -> list:
    if isinstance(meshes, LabeledMesh):
        meshes = [meshes]
    if isinstance(meshes, (str, bytes)) or not hasattr(meshes, "__len__"):
        raise TypeError(f"{name} must be a list of LabeledMesh, got {_describe(meshes)}")
    meshes = list(meshes)
    if not meshes:
        raise ValueError(f"{name} is empty")
    for i, m in enumerate(meshes):
        if not isinstance(m, LabeledMesh):
            raise TypeError(f"{name}[{i}] must be a LabeledMesh (mesh + labels), got {_describe(m)}")
    return meshes


def _as_segmenter(segmenter: Any) -> VertexSegmenter:
    if segmenter is None:
        return VertexSegmenter()
    if not isinstance(segmenter, VertexSegmenter):
        raise TypeError(f"segmenter must be a VertexSegmenter, got {_describe(segmenter)}")
    return segmenter


class _Cache:
    """Every mesh prepared once (:meth:`VertexSegmenter.prepare`: its graph, all-vertex
    signatures and per-vertex columns) for segmenters of one set of parameters, in memory
    and, with ``store``, on disk (:func:`prepare_cached`).

    ``diagrams`` optionally maps ``id(mesh)`` to precomputed raw (not normalized)
    all-vertex diagrams, which are then only normalized."""

    def __init__(self, segmenter: VertexSegmenter, diagrams: dict | None = None, store: Any = None):
        self.seg = segmenter
        self.raw = diagrams or {}
        self.disk = _as_store(store)
        self.store: dict = {}

    def get(self, lm: LabeledMesh):
        """(prepared mesh, seconds it took) of ``lm``."""
        key = id(lm)
        if key not in self.store:
            t = time.perf_counter()
            graph = MeshGraph(lm.mesh)
            raw = self.raw.get(key)
            if raw is not None:
                ds = normalized(raw, mesh_scale(graph, self.seg.normalize), self.seg.normalize)
                prepared = self.seg.prepare_signatures(ds, graph)
            else:
                prepared = prepare_cached(self.seg, graph, self.disk)
            self.store[key] = (prepared, time.perf_counter() - t)
        return self.store[key]

    def fit(self, seg: VertexSegmenter, meshes: list, labels: list) -> None:
        """``seg`` (of this cache's parameters) fit on the prepared meshes."""
        seg.fit_prepared([self.get(lm)[0] for lm in meshes], labels)

    def predict(self, seg: VertexSegmenter, lm: LabeledMesh) -> np.ndarray:
        return seg.classes_[seg.predict_proba_prepared(self.get(lm)[0]).argmax(axis=1)]


def _as_store(store: Any) -> DiagramCache | None:
    if store is None or isinstance(store, DiagramCache):
        return store
    if isinstance(store, (str, os.PathLike)):
        return DiagramCache(store)
    raise TypeError(f"cache must be a DiagramCache, a folder path or None, got {_describe(store)}")


def prepare_cached(segmenter: VertexSegmenter, mesh: Any, cache: Any = None) -> PreparedMesh:
    """``segmenter.prepare(mesh)``, kept in a :class:`~geodesic_tda.cache.DiagramCache` (or a
    folder) under the mesh's content and the parameters preparing depends on
    (:meth:`VertexSegmenter.prepare_params`, and the library version), so a rerun prepares
    each mesh once. Without a cache, it prepares the mesh.

    Examples
    --------
    >>> import tempfile
    >>> from geodesic_tda.datasets import make_humanoid
    >>> from geodesic_tda.evaluate import prepare_cached
    >>> from geodesic_tda.segmentation import VertexSegmenter
    >>> seg, lm, folder = VertexSegmenter(local_shape=False), make_humanoid(1000, seed=1), tempfile.mkdtemp()
    >>> a = prepare_cached(seg, lm, folder)    # computed and stored
    >>> b = prepare_cached(seg, lm, folder)    # read back
    >>> bool((a.columns == b.columns).all()), a.signatures == b.signatures, a.groups == b.groups
    (True, True, True)
    """
    graph = as_graph(mesh)
    store = _as_store(cache)
    if store is None:
        return segmenter.prepare(graph)
    params = segmenter.prepare_params()
    if graph.n_vertices <= params.get("signature_budget", graph.n_vertices):
        params.pop("signature_budget", None)  # every vertex signed: prepared as without it
    key = cache_key("prepared", mesh_hash(graph.mesh.vertices, graph.mesh.faces), params)
    ds = store.load_diagrams(key)
    if ds is not None:
        meta = dict(ds.metadata)
        groups = tuple((str(n), int(w)) for n, w in meta.pop("column_groups", []))
        decimated = meta.pop("decimated", False)
        sampled = meta.pop("sampled", False)
        columns = store.load_features(key) if groups else None
        parts = ("vertices", "faces", "map") if decimated else ("map",) if sampled else ()
        small = [store.load_features(f"{key}-{part}") for part in parts]
        if (not groups or columns is not None) and all(a is not None for a in small):
            ds = DiagramSet(ds.pairs, ds.offsets, ds.basepoints, meta)
            if decimated:
                return PreparedMesh(MeshGraph(small[0], small[1]), ds, columns, groups, graph, small[2])
            return PreparedMesh(graph, ds, columns, groups, vertex_map=small[0] if sampled else None)
    prepared = segmenter.prepare(graph)
    sig = prepared.signatures
    decimated = prepared.source is not None
    store.save_diagrams(key, DiagramSet(sig.pairs, sig.offsets, sig.basepoints,
                                        {**sig.metadata, "column_groups": [list(g) for g in prepared.groups],
                                         "decimated": decimated, "sampled": prepared.sampled}))
    if prepared.columns is not None:
        store.save_features(key, prepared.columns)
    if decimated:  # the decimated copy the rows are of
        small = prepared.graph.mesh
        for part, a in (("vertices", small.vertices), ("faces", small.faces), ("map", prepared.vertex_map)):
            store.save_features(f"{key}-{part}", a)
    elif prepared.sampled:  # each vertex's nearest signed vertex
        store.save_features(f"{key}-map", prepared.vertex_map)
    return prepared


def _raw_diagrams(meshes: list, diagrams: Any) -> dict | None:
    if diagrams is None:
        return None
    diagrams = list(diagrams)
    if len(diagrams) != len(meshes):
        raise ValueError(f"got {len(meshes)} meshes but {len(diagrams)} diagram sets")
    out = {}
    for i, (lm, ds) in enumerate(zip(meshes, diagrams)):
        if not isinstance(ds, DiagramSet):
            raise TypeError(f"diagrams[{i}] must be a DiagramSet, got {_describe(ds)}")
        if len(ds) != lm.n_vertices or not np.array_equal(ds.basepoints, np.arange(lm.n_vertices)):
            raise ValueError(
                f"diagrams[{i}] must hold the diagram of every vertex of mesh {_name(lm, i)} "
                f"in vertex order ({lm.n_vertices}), got {len(ds)} diagrams"
            )
        out[id(lm)] = ds
    return out


def _name(lm: LabeledMesh, i: int) -> str:
    return str(lm.id) if lm.id is not None else str(i)


def score_mesh(lm: LabeledMesh, pred: Any, test: Any = None, name: str = "", times: dict | None = None) -> MeshScore:
    """The :class:`MeshScore` of per-vertex predictions ``pred`` on ``lm``.

    ``test`` (vertex indices) restricts the accuracies to those vertices; the
    face accuracy then covers the faces all of whose vertices are tested. The benchmark's
    segmentation metrics (``segmentation``) always cover every face: they compare whole
    segmentations.
    """
    pred = as_int_labels(pred, "pred")
    y = lm.vertex_labels
    if test is None:
        vmask = np.ones(lm.n_vertices, dtype=bool)
        fmask = None
    else:
        vmask = np.zeros(lm.n_vertices, dtype=bool)
        vmask[np.asarray(test, dtype=np.int64)] = True
        fmask = vmask[lm.faces].all(axis=1)
    truth = lm.face_labels
    seg_scores = {}
    if truth is not None and truth.size and truth.min() >= 0 and (pred >= 0).all():
        seg_scores = segmentation_scores(lm, truth, vertex_to_face_labels(lm, pred)).as_dict()
    return MeshScore(
        mesh=name,
        n_vertices=lm.n_vertices,
        n_test=int((vmask & (y >= 0)).sum()),
        vertex_accuracy=vertex_accuracy(y, pred, vmask),
        face_accuracy=face_accuracy(lm, lm.face_labels, pred, fmask),
        confusion=confusion(np.where(vmask, y, -1), pred, lm.n_parts),
        times=dict(times or {}),
        segmentation=seg_scores,
    )


def _settings(seg: VertexSegmenter, **extra) -> dict:
    params = {k: (v if isinstance(v, (int, float, str, type(None), bool)) else repr(v))
              for k, v in seg.get_params(deep=False).items()}
    params.update(extra)
    return params


def within_mesh(meshes: Any, segmenter: VertexSegmenter | None = None, *, train_fraction: float = 0.05,
                random_state: Any = 0, diagrams: Any = None, cache: Any = None) -> ProtocolResult:
    """For each mesh: train on ``train_fraction`` of its vertices, test on the rest.

    The training vertices are drawn uniformly (``random_state``); the
    segmenter is trained on all of them (its ``train_size`` is overridden to
    1.0) and scored on the other vertices. ``diagrams``: optional
    precomputed all-vertex raw diagrams of each mesh
    (``MeshGraph(mesh).diagrams()``, before normalization), to skip the engine.
    ``cache``: a :class:`~geodesic_tda.cache.DiagramCache` or folder where each prepared mesh
    is kept (:func:`prepare_cached`), so reruns prepare each mesh once.

    Examples
    --------
    >>> from geodesic_tda.datasets import make_humanoid
    >>> from geodesic_tda.evaluate import within_mesh, format_table
    >>> from sklearn.ensemble import ExtraTreesClassifier
    >>> from geodesic_tda.segmentation import VertexSegmenter
    >>> seg = VertexSegmenter(classifier=ExtraTreesClassifier(50, random_state=0))
    >>> res = within_mesh([make_humanoid(1000, seed=3)], seg, train_fraction=0.2)
    >>> s = res.scores[0]
    >>> bool(res.mean > 0.8), s.n_test == s.n_vertices - round(0.2 * s.n_vertices)
    (True, True)
    """
    meshes = _as_labeled(meshes)
    seg = clone(_as_segmenter(segmenter)).set_params(train_size=1.0)
    if not 0 < train_fraction < 1:
        raise ValueError(f"train_fraction must be in (0, 1), got {train_fraction!r}")
    rng = as_rng(random_state)
    cache = _Cache(seg, _raw_diagrams(meshes, diagrams), cache)
    scores = []
    for i, lm in enumerate(meshes):
        t_sig = cache.get(lm)[1]
        n = lm.n_vertices
        train = np.sort(rng.choice(n, max(1, int(round(train_fraction * n))), replace=False))
        y = np.full(n, -1, dtype=np.int64)
        y[train] = lm.vertex_labels[train]
        t = time.perf_counter()
        cache.fit(seg, [lm], [y])
        t_fit = time.perf_counter() - t
        t = time.perf_counter()
        pred = cache.predict(seg, lm)
        t_pred = time.perf_counter() - t
        test = np.setdiff1d(np.arange(n), train)
        scores.append(score_mesh(lm, pred, test, _name(lm, i),
                                 {"signatures": t_sig, "fit": t_fit, "predict": t_pred}))
    return ProtocolResult("within-mesh", str(meshes[0].category or ""), meshes[0].part_names, scores,
                          _settings(seg, train_fraction=train_fraction))


def across_meshes(train: Any, test: Any, segmenter: VertexSegmenter | None = None, *,
                  diagrams: Any = None, cache: Any = None, _cache: _Cache | None = None) -> ProtocolResult:
    """Train on the meshes ``train``, score on each mesh of ``test`` (all vertices).

    ``diagrams``: optional precomputed raw all-vertex diagrams of
    ``train + test``; ``cache``: where prepared meshes are kept (see :func:`within_mesh`).
    """
    train = _as_labeled(train, "train")
    test = _as_labeled(test, "test")
    seg = clone(_as_segmenter(segmenter))
    cache = _cache or _Cache(seg, _raw_diagrams(train + test, diagrams), cache)
    names = train[0].part_names
    for i, lm in enumerate(train + test):
        if lm.part_names != names:
            raise ValueError(
                f"all meshes must share part names (label order): mesh {_name(lm, i)} has "
                f"{lm.part_names}, expected {names}"
            )
    for lm in train:
        cache.get(lm)
    t = time.perf_counter()
    cache.fit(seg, train, [lm.vertex_labels for lm in train])
    t_fit = time.perf_counter() - t
    scores = []
    for i, lm in enumerate(test):
        t_sig = cache.get(lm)[1]
        t = time.perf_counter()
        pred = cache.predict(seg, lm)
        t_pred = time.perf_counter() - t
        scores.append(score_mesh(lm, pred, None, _name(lm, i),
                                 {"signatures": t_sig, "fit": t_fit, "predict": t_pred}))
    return ProtocolResult("across-meshes", str(test[0].category or ""), names, scores, _settings(seg))


def leave_one_mesh_out(meshes: Any, segmenter: VertexSegmenter | None = None, *,
                       diagrams: Any = None, cache: Any = None) -> ProtocolResult:
    """For each mesh, train on all the others and score on it.

    ``diagrams``: optional precomputed raw all-vertex diagrams of each mesh; ``cache``: where
    prepared meshes are kept (see :func:`within_mesh`).

    Examples
    --------
    >>> from geodesic_tda.datasets import make_humanoid_dataset
    >>> from geodesic_tda.evaluate import leave_one_mesh_out, format_table
    >>> from sklearn.ensemble import ExtraTreesClassifier
    >>> from geodesic_tda.segmentation import VertexSegmenter
    >>> seg = VertexSegmenter(classifier=ExtraTreesClassifier(50, random_state=0),
    ...                       train_size=300, random_state=0)
    >>> res = leave_one_mesh_out(make_humanoid_dataset(3, 1000, seed=2), seg)
    >>> len(res.scores), bool(res.mean > 0.5)
    (3, True)
    >>> print(format_table(res).splitlines()[0])
    leave-one-mesh-out  Humanoid  (per-vertex accuracy; face: area-weighted per-face; RI err: 1 - Rand Index, %)
    """
    meshes = _as_labeled(meshes)
    if len(meshes) < 2:
        raise ValueError(f"leave-one-mesh-out needs at least 2 meshes, got {len(meshes)}")
    seg = clone(_as_segmenter(segmenter))
    cache = _Cache(seg, _raw_diagrams(meshes, diagrams), cache)
    scores = []
    for i in range(len(meshes)):
        rest = meshes[:i] + meshes[i + 1:]
        r = across_meshes(rest, [meshes[i]], seg, _cache=cache)
        s = r.scores[0]
        s.mesh = _name(meshes[i], i)
        scores.append(s)
    return ProtocolResult("leave-one-mesh-out", str(meshes[0].category or ""), meshes[0].part_names,
                          scores, _settings(seg))


# ---------------------------------------------------------------------------------------------
# text table
# ---------------------------------------------------------------------------------------------
def format_table(result: ProtocolResult | list, confusion_matrix: bool = False) -> str:
    """A plain-text table of a :class:`ProtocolResult` (or a list of them).

    One line per mesh (vertices, tested vertices, per-vertex and per-face
    accuracy, seconds of each stage), then the mean and the minimum; with
    ``confusion_matrix=True`` the summed per-part confusion matrix too.
    """
    if isinstance(result, (list, tuple)):
        return "\n\n".join(format_table(r, confusion_matrix) for r in result)
    if not isinstance(result, ProtocolResult):
        raise TypeError(f"result must be a ProtocolResult, got {_describe(result)}")
    lines = [f"{result.protocol}  {result.category}  (per-vertex accuracy; face: area-weighted per-face; "
             f"RI err: 1 - Rand Index, %)",
             f"{'mesh':>8} {'vertices':>9} {'tested':>7} {'vertex':>7} {'face':>7} {'RI err':>7} "
             f"{'sig s':>6} {'fit s':>6} {'pred s':>6}"]
    for s in result.scores:
        t = s.times
        lines.append(f"{s.mesh:>8} {s.n_vertices:>9} {s.n_test:>7} {s.vertex_accuracy:>7.3f} "
                     f"{s.face_accuracy:>7.3f} {100 * s.rand_index_error:>7.2f} {t.get('signatures', np.nan):>6.1f} "
                     f"{t.get('fit', np.nan):>6.1f} {t.get('predict', np.nan):>6.1f}")
    lines.append(f"{'mean':>8} {'':>9} {'':>7} {result.mean:>7.3f} {result.mean_face:>7.3f} "
                 f"{100 * result.mean_rand_index_error:>7.2f}")
    lines.append(f"{'min':>8} {'':>9} {'':>7} {result.min:>7.3f}")
    if confusion_matrix:
        names = [n[:8] for n in result.part_names]
        C = result.confusion
        lines.append("")
        lines.append("confusion (rows: true part, columns: predicted)")
        lines.append(f"{'':>10}" + "".join(f"{n:>9}" for n in names))
        for n, row in zip(names, C):
            lines.append(f"{n:>10}" + "".join(f"{v:>9d}" for v in row))
    return "\n".join(lines)
