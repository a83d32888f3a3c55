"""Orienting the principal frame by the parts (the segmenter's ``align_frame`` option).

The frame coordinates (:func:`~geodesic_tda.geometry.frame_features`) take each axis'
sign from the shape's third moments, which is arbitrary along an axis of near symmetry.
:func:`align_training_frames` flips each training mesh's axes so that the per-part
centroids agree across meshes; :func:`aligned_probabilities` flips a new mesh's axes
towards them by the centroids of the predicted parts.
"""

from __future__ import annotations

import warnings

import numpy as np

from .features import FeatureLayout

__all__ = ["SIGN_PATTERNS", "class_centroids", "nearest_signs", "frame_columns", "align_training_frames",
           "aligned_probabilities"]

#: The 8 sign patterns of three axes, no flip first.
SIGN_PATTERNS = np.array([[a, b, c] for a in (1.0, -1.0) for b in (1.0, -1.0) for c in (1.0, -1.0)])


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
