"""How much of a mesh each part covers: the range the training meshes give
(:func:`coverage_ranges`), and a new mesh's probabilities biased into it (:func:`fit_coverage`),
the segmenter's ``coverage`` step.

A part that every training mesh has covers a share of the surface within a range (an
Armadillo's back shell 11 to 16% of its area on the ten meshes of the benchmark). Where the
classifier gives a new mesh much less of a part than that range allows, widened by its own
width at each end (a shell taken for torso), the vertices where that part came nearest to
winning are the ones it lost. Each part whose predicted share falls outside its range gets
one factor on its probability column, the one that brings its share to the nearer end of the
range; the factor is found exactly from the rows' ratios, not by search.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SLACK", "MAX_BIAS", "coverage_ranges", "fit_coverage"]

#: :func:`coverage_ranges` moves each end of a class's range out by this times the range's
#: width. Nine training meshes give a narrow range, and a tenth mesh lies outside the least
#: and most of nine one time in five (2 in 10); the range itself moved whole folds of Chair
#: and Cup that were right (``benchmarks/results/coverage_screen.md``).
SLACK = 1.0

#: The largest factor :func:`fit_coverage` puts on a probability column is ``exp(MAX_BIAS)``
#: (and the smallest ``exp(-MAX_BIAS)``): a part the classifier gives a vertex 400 times less
#: than the vertex's best part stays lost.
MAX_BIAS = 6.0


def coverage_ranges(areas: list, index: list, n_classes: int, slack: float = SLACK) -> np.ndarray:
    """The share of the surface each class may cover on a new mesh, from the training meshes
    (``areas``: each mesh's vertex areas; ``index``: its vertices' class indices, -1 for
    none): ``(2, n_classes)``, for a class that every mesh has, the least and the most share
    over the meshes, each end moved out by ``slack`` times the width between them (within 0
    and 1); ``(0, 1)``, no constraint, for a class that some mesh lacks."""
    shares = np.array([np.bincount(i[i >= 0], weights=a[i >= 0], minlength=n_classes) / a.sum()
                       for a, i in zip(areas, index)])
    every = (shares > 0).all(axis=0)
    least, most = shares.min(axis=0), shares.max(axis=0)
    out = float(slack) * (most - least)
    return np.array([np.where(every, np.maximum(least - out, 0.0), 0.0),
                     np.where(every, np.minimum(most + out, 1.0), 1.0)])


def _share(labels: np.ndarray, areas: np.ndarray, c: int) -> float:
    return float(areas[labels == c].sum() / areas.sum())


def fit_coverage(P: np.ndarray, areas: np.ndarray, ranges: np.ndarray, sweeps: int = 4) -> np.ndarray:
    """``P`` (rows: a mesh's vertices, ``areas`` theirs; columns: classes) with each class whose
    argmax share of the area lies outside ``ranges`` (:func:`coverage_ranges`) multiplied by the
    factor that brings it to the nearer end: a class below its least share gains the rows
    where its ratio to the row's best other class is highest, one above its most loses those
    where it is lowest. A class's factor, over all rounds, is at most ``exp(MAX_BIAS)`` (at
    least its inverse), so a class can fall short of its range. Classes are taken in turn,
    for up to ``sweeps`` rounds while any moved. Rows renormalized; ``P`` itself is returned
    where every class is in its range."""
    P = np.asarray(P, dtype=np.float64)
    w = np.asarray(areas, dtype=np.float64)
    lo, hi = ranges
    bias = np.zeros(P.shape[1])  # the log-factor of each column, within +-MAX_BIAS in all
    out = P
    for _ in range(int(sweeps)):
        moved = False
        for c in range(P.shape[1]):
            share = _share(out.argmax(axis=1), w, c)
            if lo[c] <= share <= hi[c]:
                continue
            others = np.delete(out, c, axis=1).max(axis=1)
            with np.errstate(divide="ignore"):
                t = np.log(others) - np.log(out[:, c])  # the row is c's once the log-factor passes t
            order = np.argsort(t, kind="stable")
            covered = np.cumsum(w[order]) / w.sum()
            if share < lo[c]:  # the fewest rows, by t, that cover lo: the factor passes the last one's t
                m = min(int(np.searchsorted(covered, lo[c])), len(t) - 1)
                step = t[order[m]] + 1e-9
            else:  # the most rows, by t, that stay within hi: the factor stops short of the next one's t
                m = int(np.searchsorted(covered, hi[c], side="right"))
                step = t[order[m]] - 1e-9 if m < len(t) else 0.0
            new = float(np.clip(bias[c] + step, -MAX_BIAS, MAX_BIAS))
            if new == bias[c]:
                continue
            bias[c] = new
            out = P * np.exp(bias)
            moved = True
        if not moved:
            break
    if out is P:
        return P
    return out / out.sum(axis=1, keepdims=True)
