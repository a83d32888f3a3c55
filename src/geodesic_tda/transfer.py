"""Segment meshes too big to sign every vertex: predict on fewer, transfer to all.

Signing every vertex of a mesh costs ``n`` Dijkstra sweeps of ``n`` vertices
(about 11 minutes for 100k vertices on 2 cores). :func:`predict_large` signs
fewer vertices and transfers the prediction to every vertex:

* ``method="decimate"``: quadric-error edge collapse (:func:`decimate`) to
  ``size`` vertices, the segmenter's classification (signatures of every
  vertex, neighbourhood features over the small mesh) there, then its
  class probabilities carried to the full mesh. The cost is that of a mesh
  of ``size`` vertices. Signatures are divided by the geodesic diameter
  (``normalize="diameter"``), which decimation keeps within a few percent,
  so they are comparable with those the segmenter was trained on.
* ``method="sample"``: signatures at ``size`` random basepoints of the full
  mesh only (``size`` sweeps of ``n`` vertices). The segmenter's
  neighbourhood features (averages of the feature vectors over growing
  neighbourhoods: heat diffusion on the surface, or walks along the edges)
  need the features of every vertex: here
  each vertex takes the features of its geodesically nearest basepoint (a
  geodesic Voronoi diagram, one multi-source Dijkstra sweep), the averages
  are taken over the full mesh, read at the basepoints, and classified there:
  the route the segmenter itself takes on a mesh above its
  ``signature_budget``, there at a spread sample of vertices.

Unsmoothed probabilities, not labels, are transferred
(:func:`transfer_labels`), then smoothed once, over the full mesh, with the
segmenter's own smoothing
(:func:`~geodesic_tda.segmentation.smooth_probabilities`), so part
boundaries follow the fine mesh and the smoothing has the reach it was
tuned for; the label is the most probable class. (Smoothing on the small
mesh as well, as ``segmenter.predict_proba(small)`` does, cost 0.07 of
accuracy at 10% of the vertices on a humanoid: 100 steps on a coarse mesh
reach much further.)

Transfers (``transfer=``)
-------------------------
* ``"map"`` (decimation only): each vertex takes the value of the small
  vertex it was collapsed into, read from the collapse history; exact and
  free, and it never jumps between parts that touch in space.
* ``"nearest"``: the nearest source point in space (``k`` nearest with
  inverse-distance weights for ``k > 1``), with a k-d tree.
* ``"geodesic"``: each source point is snapped to its nearest target
  vertex, and every target vertex takes the value of the snapped vertex
  nearest along the target's edge graph (multi-source Dijkstra): geodesic
  voting, immune to parts that touch in space.

Examples
--------
>>> from sklearn.ensemble import ExtraTreesClassifier
>>> from geodesic_tda.datasets import make_humanoid, make_humanoid_dataset
>>> from geodesic_tda.segmentation import VertexSegmenter
>>> from geodesic_tda.transfer import predict_large
>>> seg = VertexSegmenter(classifier=ExtraTreesClassifier(50, random_state=0), train_size=300,
...                       random_state=0, n_jobs=1).fit(make_humanoid_dataset(2, 1500, seed=1))
>>> big = make_humanoid(4000, seed=7)
>>> pred = predict_large(seg, big, method="sample", size=400, random_state=0)
>>> pred.shape == (big.n_vertices,)
True
>>> bool((pred == big.vertex_labels).mean() > 0.6)
True
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from ._validation import as_choice, as_n_threads, as_positive_int, as_vertices
from ._validation import describe as _describe
from .datasets.labels import LabeledMesh
from .geometry.decimate import DECIMATION_BACKENDS, Decimation, decimate, vertex_count
from .geometry.sampling import geodesic_voronoi, nearest_seed
from .mesh import Mesh, as_mesh
from .persistence import MeshGraph, as_graph

__all__ = [
    "TRANSFERS",
    "LARGE_METHODS",
    "DECIMATION_BACKENDS",
    "Decimation",
    "decimate",
    "transfer_labels",
    "geodesic_voronoi",
    "predict_large",
    "vertex_count",
]

TRANSFERS = ("nearest", "geodesic")
LARGE_METHODS = ("decimate", "sample")


# ---------------------------------------------------------------------------------------------
# transfers
# ---------------------------------------------------------------------------------------------
def _source_points(source: Any) -> np.ndarray:
    if isinstance(source, (LabeledMesh, MeshGraph, Mesh)) or (
        hasattr(source, "vertices") and hasattr(source, "faces")
    ):
        return as_mesh(source, name="source").vertices
    if isinstance(source, (tuple, list)) and len(source) == 2 and np.ndim(source[0]) == 2:
        return as_mesh(source, name="source").vertices
    return as_vertices(source, "source")


def _as_values(values: Any, n: int) -> tuple[np.ndarray, np.ndarray | None]:
    """(n, c) float weights to average and, for labels, the class of each column."""
    arr = np.asarray(values)
    if arr.dtype == np.bool_ or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise TypeError(f"values must be integer labels (n,) or probabilities (n, c), got {_describe(arr)}")
    if arr.ndim not in (1, 2) or arr.shape[0] != n:
        raise ValueError(
            f"values must have one row per source point: shape ({n},) labels or ({n}, c) "
            f"probabilities, got shape {arr.shape}"
        )
    if arr.ndim == 2:
        arr = np.asarray(arr, dtype=np.float64)
        if not np.isfinite(arr).all():
            raise ValueError("values (probabilities) must be finite")
        return arr, None
    if not np.issubdtype(arr.dtype, np.integer):
        if not (np.isfinite(arr).all() and np.array_equal(arr, np.round(arr))):
            raise TypeError(
                "values must be integer labels (n,) or probabilities (n, c); got a 1-D float array "
                "with non-integer values"
            )
    arr = arr.astype(np.int64)
    if arr.size and arr.min() < -1:
        raise ValueError(f"labels must be >= 0, or -1 for unknown, got {int(arr.min())}")
    classes, inverse = np.unique(arr, return_inverse=True)
    onehot = np.zeros((n, classes.size))
    onehot[np.arange(n), inverse] = 1.0
    keep = classes >= 0
    return onehot[:, keep], classes[keep]


def transfer_labels(source: Any, values: Any, target: Any, *, method: str = "nearest",
                    k: int = 1) -> np.ndarray:
    """Carry per-point labels or probabilities from ``source`` to every vertex of ``target``.

    Parameters
    ----------
    source : (n, 3) array of points, or a mesh (its vertices)
        Where the values are known, in the space of ``target``.
    values : array_like, shape (n,) of int, or (n, c) of float
        Labels (``-1``: unknown, never transferred) or class probabilities
        (any per-point weights, averaged as they are).
    target : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    method : {"nearest", "geodesic"}, default "nearest"
        ``"nearest"``: the ``k`` nearest source points in space, weighted by
        ``1 / distance`` (only the coincident ones when some coincide).
        ``"geodesic"``: each source point is snapped to its nearest target
        vertex; every target vertex takes the average of the points snapped
        to its nearest snapped vertex along the edge graph
        (:func:`geodesic_voronoi`). Vertices no snapped vertex reaches (a
        component without source point) fall back to ``"nearest"``.
    k : int, default 1
        Neighbours for ``"nearest"`` (``"geodesic"`` takes only 1).

    Returns
    -------
    ndarray
        ``(n_target,)`` labels (a weighted vote; ties go to the smaller
        label) for 1-D ``values``, ``(n_target, c)`` averaged probabilities
        for 2-D ``values``.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.transfer import transfer_labels
    >>> strip = ([[i, i % 2, 0] for i in range(6)], [[i, i + 1, i + 2] for i in range(4)])
    >>> transfer_labels([[0.1, 0, 0], [4.9, 1, 0]], [3, 7], strip, method="geodesic").tolist()
    [3, 3, 3, 7, 7, 7]
    >>> transfer_labels([[0, 0, 0], [5, 1, 0]], [[1.0, 0.0], [0.0, 1.0]], strip, k=2)[2].round(3)  # 1/2 : 1/sqrt(10)
    array([0.613, 0.387])
    """
    method = as_choice(method, TRANSFERS, "method")
    k = as_positive_int(k, "k")
    if method == "geodesic" and k != 1:
        raise ValueError(f"k={k} is for method='nearest'; method='geodesic' takes the nearest seed only")
    points = _source_points(source)
    weights, classes = _as_values(values, points.shape[0])
    known = weights.sum(axis=1) > 0 if classes is not None else np.ones(points.shape[0], dtype=bool)
    if not known.any():
        raise ValueError("values: no source point has a known label (all are -1)")
    points, weights = points[known], weights[known]
    if method == "nearest":
        tm = as_mesh(target, name="target")
        out = _nearest(points, weights, tm.vertices, k)
    else:
        graph = as_graph(target, "target")
        tv = graph.mesh.vertices
        _, snapped = cKDTree(tv).query(points)
        unique, inverse = np.unique(snapped, return_inverse=True)
        seed_values = np.zeros((unique.size, weights.shape[1]))
        np.add.at(seed_values, inverse, weights)
        counts = np.bincount(inverse, minlength=unique.size).astype(np.float64)
        seed_values /= counts[:, None]
        nearest, _ = geodesic_voronoi(graph, unique)
        out = np.empty((tv.shape[0], weights.shape[1]))
        reached = nearest >= 0
        out[reached] = seed_values[nearest[reached]]
        if not reached.all():
            out[~reached] = _nearest(points, weights, tv[~reached], 1)
    if classes is None:
        return out
    return classes[np.argmax(out, axis=1)]


def _nearest(points: np.ndarray, weights: np.ndarray, query: np.ndarray, k: int) -> np.ndarray:
    k = min(k, points.shape[0])
    d, j = cKDTree(points).query(query, k=k)
    if k == 1:
        return weights[j]
    d, j = np.atleast_2d(d), np.atleast_2d(j)
    zero = d == 0
    w = np.where(zero.any(axis=1, keepdims=True), zero.astype(np.float64), 1.0 / np.where(zero, 1.0, d))
    w /= w.sum(axis=1, keepdims=True)
    return np.einsum("qk,qkc->qc", w, weights[j])


# ---------------------------------------------------------------------------------------------
# prediction on big meshes
# ---------------------------------------------------------------------------------------------
def _mesh_proba(segmenter, graph: MeshGraph, n_threads: int) -> np.ndarray:
    """Unsmoothed class probabilities of every vertex (all-vertex signatures)."""
    return segmenter.classify_prepared(segmenter.prepare(graph, n_threads=n_threads))


def predict_large(segmenter: Any, mesh: Any, *, method: str = "decimate", size: Any = 5000,
                  transfer: str | None = None, smooth: bool = True, random_state: Any = None,
                  return_proba: bool = False) -> np.ndarray:
    """Part label of every vertex of ``mesh``, signing only ``size`` vertices.

    Parameters
    ----------
    segmenter : VertexSegmenter
        Fitted (trained on meshes of any size: signatures are normalized).
        Its ``n_jobs`` sets the engine's threads.
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    method : {"decimate", "sample"}, default "decimate"
        Predict on a quadric-decimated copy of ``size`` vertices
        (:func:`decimate`), or at ``size`` random basepoints of the mesh
        itself (see the module's documentation).
    size : int or float, default 5000
        Vertices to sign: an int, or a fraction in ``(0, 1]`` of the mesh's.
        A mesh no bigger than ``size`` is predicted whole, as
        ``segmenter.predict_proba`` does (the same probabilities).
    transfer : {"map", "nearest", "geodesic"}, optional
        How values reach every vertex (:func:`transfer_labels`); ``"map"``,
        the collapse history, is for ``"decimate"`` only. Default ``"map"``
        for ``"decimate"``, ``"geodesic"`` for ``"sample"``.
    smooth : bool, default True
        Post-process the transferred probabilities over the full mesh as
        the segmenter's ``predict_proba`` does (its smoothing, and its
        removal of small label islands where it has ``min_island``); the
        only smoothing: False gives the classifier's raw probabilities,
        transferred.
    random_state : int, Generator or None
        The basepoints of ``"sample"``.
    return_proba : bool, default False
        Return the ``(n_vertices, n_classes)`` probabilities (columns in the
        order of ``segmenter.classes_``) instead of labels.

    Returns
    -------
    ndarray
        ``(n_vertices,)`` labels from ``segmenter.classes_``, or
        probabilities with ``return_proba``.
    """
    from sklearn.utils.validation import check_is_fitted

    if not (hasattr(segmenter, "predict_proba") and hasattr(segmenter, "neighbourhood")):
        raise TypeError(f"segmenter must be a fitted VertexSegmenter, got {_describe(segmenter)}")
    check_is_fitted(segmenter, "classifier_")
    method = as_choice(method, LARGE_METHODS, "method")
    if transfer is None:
        transfer = "map" if method == "decimate" else "geodesic"
    allowed = ("map",) + TRANSFERS if method == "decimate" else TRANSFERS
    transfer = as_choice(transfer, allowed, "transfer")
    for name, flag in (("smooth", smooth), ("return_proba", return_proba)):
        if not isinstance(flag, (bool, np.bool_)):
            raise TypeError(f"{name} must be True or False, got {_describe(flag)}")
    n_threads = as_n_threads(segmenter.n_jobs, "segmenter.n_jobs")
    graph = as_graph(mesh, "mesh")
    n = graph.n_vertices
    m = vertex_count(size, n)
    if m >= n:
        P = _mesh_proba(segmenter, graph, n_threads)
    elif method == "decimate":
        dec = decimate(graph.mesh, m)
        P_small = _mesh_proba(segmenter, MeshGraph(dec.mesh), n_threads)
        if transfer == "map":
            P = P_small[dec.vertex_map]
        else:
            P = transfer_labels(dec.mesh.vertices, P_small, graph, method=transfer)
    else:
        rng = np.random.default_rng(random_state)
        basepoints = np.sort(rng.choice(n, size=m, replace=False))
        owner = nearest_seed(graph, basepoints)
        # signed at the basepoints, averaged over the mesh with each vertex holding its
        # basepoint's row: the segmenter's own sampled route (a PreparedMesh with a vertex map)
        sample = dataclasses.replace(segmenter.prepare(graph, basepoints, n_threads=n_threads), vertex_map=owner)
        P_s = segmenter.classify(segmenter.features(sample))
        if transfer == "geodesic":  # the basepoints are vertices: their own Voronoi cells
            P = P_s[owner]
        else:
            P = transfer_labels(graph.mesh.vertices[basepoints], P_s, graph, method="nearest")
    if smooth:
        P = segmenter.postprocess(graph, P)
    if return_proba:
        return P
    return np.asarray(segmenter.classes_)[np.argmax(P, axis=1)]
