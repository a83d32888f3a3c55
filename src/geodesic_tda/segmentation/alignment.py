"""Orienting the frames by the parts: the principal frame (the segmenter's ``align_frame``
option) and the training meshes' own axes (its ``orient_training`` option).

The frame coordinates (:func:`~geodesic_tda.geometry.frame_features`) take each axis'
sign from the shape's third moments, which is arbitrary along an axis of near symmetry.
:func:`align_training_frames` flips each training mesh's axes so that the per-part
centroids agree across meshes; :func:`aligned_probabilities` flips a new mesh's axes
towards them by the centroids of the predicted parts.

:func:`orient_training_meshes` turns each training mesh's own axes (the ``mesh_frame``
columns, :func:`~geodesic_tda.geometry.mesh_frame_features`) by the proper rotation that
brings its parts' centroids nearest the other training meshes' (:func:`part_rotation`,
Kabsch), into the orientation that most of them share; a new mesh is taken as given.
"""

from __future__ import annotations

import warnings

import numpy as np
from sklearn.base import clone

from .features import FeatureLayout

__all__ = ["SIGN_PATTERNS", "class_centroids", "nearest_signs", "frame_columns", "align_training_frames",
           "aligned_probabilities", "LINE", "part_rotation", "rotation_angle", "orient_training_meshes",
           "orientation_scores"]

#: The 8 sign patterns of three axes, no flip first.
SIGN_PATTERNS = np.array([[a, b, c] for a in (1.0, -1.0) for b in (1.0, -1.0) for c in (1.0, -1.0)])

#: :func:`orient_training_meshes`: centroids whose second singular value is under this
#: fraction of the first lie near a line, and only the line is turned.
LINE = 0.2


def class_centroids(X, classes, n_classes):
    """Mean row of ``X`` for each class index ``0..n_classes-1`` (NaN rows for absent ones)."""
    out = np.full((n_classes, X.shape[1]), np.nan)
    count = np.bincount(classes, minlength=n_classes)
    for a in range(X.shape[1]):
        total = np.bincount(classes, weights=X[:, a], minlength=n_classes)
        out[count > 0, a] = total[count > 0] / count[count > 0]
    return out


def nearest_signs(cent, ref):
    """The axis sign pattern (of the 8, no flip first) that brings the centroids ``cent``
    nearest ``ref`` (squared distances over the parts both have)."""
    both = ~(np.isnan(cent).any(axis=1) | np.isnan(ref).any(axis=1))
    if not both.any():
        return SIGN_PATTERNS[0]
    cost = [np.sum((s * cent[both] - ref[both]) ** 2) for s in SIGN_PATTERNS]
    return SIGN_PATTERNS[int(np.argmin(cost))]



def frame_columns(layout: FeatureLayout) -> np.ndarray:
    """Column indices ``(3, k)`` of the coordinates along each frame axis in a row of
    ``layout``: the frame's first 3 columns (and the branch tips' frame coordinates, the
    first 3 of the branch columns) in every block (a sign change commutes with the
    neighbourhood averages). Column 0 of the result: the vertices' own coordinates, in
    the first block."""
    groups = ("frame", "branches") if "branches" in layout.names() else ("frame",)
    return np.array([[layout.columns(g, k)[a] for g in groups for k in range(1 + layout.n_scales)]
                     for a in range(3)])


def align_training_frames(blocks: list, labels: list, cols: np.ndarray) -> tuple:
    """Flip the frame axes of each training mesh (``blocks``: its feature rows, changed in
    place; ``cols``: :func:`frame_columns`) so that the meshes' per-part centroids agree:
    from the first mesh's, each mesh takes the sign pattern nearest the mean of the
    others, until no sign changes. Returns ``(classes, reference, signs)``: the classes,
    the aligned mean centroid of each part ``(n_parts, 3)`` and each mesh's signs."""
    classes = np.unique(np.concatenate(labels))
    cents = [class_centroids(B[:, cols[:, 0]], np.searchsorted(classes, y), classes.size)
             for B, y in zip(blocks, labels)]
    signs = [np.ones(3) for _ in cents]
    ref = cents[0]
    for _ in range(20):
        new = [nearest_signs(c, ref) for c in cents]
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
    return classes, ref, np.array(signs)


def aligned_probabilities(predict_proba, X: np.ndarray, P: np.ndarray, cols: np.ndarray,
                          reference: np.ndarray) -> np.ndarray:
    """Take the centroid of each predicted part (``P``'s argmax) in the frame coordinates
    of ``X``, flip the axes whose sign pattern brings them nearest ``reference`` (one row
    per column of ``P``), predict again with ``predict_proba``; until no axis flips (at
    most 4 rounds, stopping if a pattern comes back)."""
    total, seen = np.ones(3), {(1.0, 1.0, 1.0)}
    for _ in range(4):
        cent = class_centroids(X[:, cols[:, 0]], P.argmax(axis=1), P.shape[1])
        s = nearest_signs(cent, reference)
        total = total * s
        if (s > 0).all() or tuple(total) in seen:
            break
        seen.add(tuple(total))
        X = X.copy()
        flip = cols[s < 0].ravel()
        X[:, flip] = -X[:, flip]
        P = np.asarray(predict_proba(X), dtype=np.float64)
    return P


def part_rotation(cent, ref, weights, line: float = 0.0):
    """The proper rotation ``R`` (3 x 3) minimizing ``sum_i w_i |R c_i - r_i|^2`` over the
    parts both centroid arrays have (rows of ``cent`` and ``ref``, NaN rows absent; Kabsch);
    the identity where fewer than 3 parts are shared.

    Where the weighted centroids lie near a line through the origin (the second singular
    value of their cross-covariance with ``ref`` under ``line`` times the first), the turn
    about that line is not fixed by them; then only the line is turned, by the smallest
    rotation taking its direction where ``R`` takes it."""
    both = ~(np.isnan(cent).any(axis=1) | np.isnan(ref).any(axis=1))
    if both.sum() < 3:
        return np.eye(3)
    w = np.asarray(weights, dtype=np.float64)[both]
    U, sv, Vt = np.linalg.svd((cent[both] * w[:, None]).T @ ref[both])
    d = 1.0 if np.linalg.det(Vt.T @ U.T) >= 0 else -1.0
    R = Vt.T @ np.diag([1.0, 1.0, d]) @ U.T
    if sv[1] >= line * sv[0]:
        return R
    u = U[:, 0]
    v = R @ u
    axis, c = np.cross(u, v), float(np.clip(u @ v, -1.0, 1.0))
    s = np.linalg.norm(axis)
    if s < 1e-12:  # the line is not turned (or turned end over end: about any normal to it)
        return np.eye(3) if c > 0 else R
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]]) / s
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def rotation_angle(R) -> float:
    """The angle of the rotation ``R``, in degrees."""
    return float(np.degrees(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))))


def orient_training_meshes(blocks: list, labels: list, layout: FeatureLayout, rounds: int = 10,
                           line: float = LINE) -> np.ndarray:
    """Turn the ``mesh_frame`` columns of each training mesh's feature rows (``blocks``,
    changed in place; position and normal, in every block of ``layout``: a rotation
    commutes with the neighbourhood averages) so that the meshes' parts sit alike.

    Each mesh's per-part centroids of its rows (``labels``) are brought by a proper rotation
    (:func:`part_rotation`, parts weighted by the square root of their row counts; only the
    line turned where the centroids lie near one, by ``line``) nearest
    the mean of all meshes' turned centroids, from the first mesh's, for ``rounds`` rounds.
    The common frame is then the one of the mesh whose rotation is nearest the others' (the
    medoid, by :func:`rotation_angle`), so meshes given in the orientation most of them
    share are hardly turned. Returns the rotations, ``(n_meshes, 3, 3)``."""
    pos = [layout.columns("mesh_frame", k)[:3] for k in range(1 + layout.n_scales)]
    nrm = [layout.columns("mesh_frame", k)[3:] for k in range(1 + layout.n_scales)]
    classes = np.unique(np.concatenate(labels))
    index = [np.searchsorted(classes, y) for y in labels]
    cents = [class_centroids(B[:, pos[0]], i, classes.size) for B, i in zip(blocks, index)]
    weights = [np.sqrt(np.bincount(i, minlength=classes.size)) for i in index]
    ref, rotations = cents[0], [np.eye(3) for _ in cents]
    for _ in range(rounds):
        rotations = [part_rotation(c, ref, w, line) for c, w in zip(cents, weights)]
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # a part absent from every mesh
            ref = np.nanmean([c @ R.T for c, R in zip(cents, rotations)], axis=0)
    medoid = int(np.argmin([sum(rotation_angle(R @ Q.T) for R in rotations) for Q in rotations]))
    rotations = np.array([rotations[medoid].T @ R for R in rotations])
    for B, R in zip(blocks, rotations):
        for cols in pos + nrm:
            B[:, cols] = B[:, cols] @ R.T
    return rotations


def orientation_scores(classifier, given: list, turned: list, labels: list, n_folds: int = 3,
                       max_rows: int = 1000) -> tuple:
    """Whether turning the training meshes (:func:`orient_training_meshes`) helps to predict a
    mesh taken as given: the meshes are dealt into ``n_folds`` folds in turn; each fold's
    rows as given (``given``; at most ``max_rows`` of each mesh, evenly spaced) are predicted by
    ``classifier`` (cloned) fitted on the other folds' rows as given, and by one fitted on
    them turned (``turned``). Returns the two mean per-mesh accuracies ``(given, turned)``."""
    k = min(int(n_folds), len(given))
    if k < 2:
        return float("nan"), float("nan")
    fold = np.arange(len(given)) % k
    rows = [np.unique(np.linspace(0, len(y) - 1, min(max_rows, len(y))).astype(np.intp)) for y in labels]
    scores = ([], [])
    for f in range(k):
        train = np.flatnonzero(fold != f)
        y = np.concatenate([labels[i][rows[i]] for i in train])
        for arm, blocks in enumerate((given, turned)):
            clf = clone(classifier).fit(np.vstack([blocks[i][rows[i]] for i in train]), y)
            for i in np.flatnonzero(fold == f):
                scores[arm].append(float(np.mean(clf.predict(given[i][rows[i]]) == labels[i][rows[i]])))
    return float(np.mean(scores[0])), float(np.mean(scores[1]))
