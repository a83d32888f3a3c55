"""Vectorizations of persistence diagrams as scikit-learn transformers.

:class:`Landscape`, :class:`Silhouette`, :class:`PersistenceImage`,
:class:`BettiCurve` and :class:`TopologicalVector` have the parameter names,
defaults and outputs of their ``gudhi.representations`` namesakes, so a GUDHI
pipeline switches by changing the import. :class:`DiagramSelector`,
:class:`DiagramScaler` and :class:`Clamping` are the preprocessing steps the
literature puts in front of them (drop or clamp the points at infinite death).

Every transformer takes a :class:`~geodesic_tda.DiagramSet` or a list of
``(m, 2)`` arrays. A whole set is computed in one batch over the flat pairs
and offsets, with no Python loop over diagrams: landscapes, silhouettes and
persistence images by the C++ kernels of ``geodesic_tda._core`` (over all
cores; the result does not depend on the thread count), the others in
vectorized numpy (only loops over chunks of diagrams, to bound memory, and
over the few output levels). Without the compiled extension, numpy versions
of the three C++ kernels stand in.

Points at infinite death
------------------------
A set straight from the engine has one essential point ``(b, inf)`` per
diagram. What each vectorizer does with it:

=====================  ==============================  =========================================
transformer            GUDHI 3.13                      here
=====================  ==============================  =========================================
Landscape, Silhouette  ``nan`` in the output            ``ValueError`` saying how to drop/clamp
PersistenceImage       ``fit`` raises; ``transform``    the point contributes nothing (its
                       gives it zero mass               Gaussian sits at infinite persistence);
                                                        ``fit`` learns ranges from finite points
BettiCurve             ``transform`` counts it from     the same; ``fit`` learns the range from
                       its birth on; ``fit`` gives a    the finite coordinates
                       grid of ``-inf``
TopologicalVector      ``RuntimeError``                 extended reals: an essential point is at
                                                        infinite distance from everything finite
                                                        and from the diagonal, so a pair (essential,
                                                        q) scores ``pers(q) / 2`` and two essential
                                                        points score ``|b_p - b_q|``
=====================  ==============================  =========================================

The usual recipe is to drop them, ``DiagramSelector(use=True)``, or to clamp
their death to the largest filtration value (``0`` for ``f = -d_x``), which
keeps the eccentricity ``-b`` as a finite point:
``DiagramScaler(use=True, scalers=[([1], Clamping(maximum=0.0))])``.

Examples
--------
>>> import numpy as np
>>> from sklearn.pipeline import make_pipeline
>>> from geodesic_tda import DiagramSet
>>> from geodesic_tda.vectorize import DiagramSelector, Landscape
>>> ds = DiagramSet.from_list([np.array([[-3.0, np.inf], [-2.0, -1.0]]),
...                            np.array([[-2.5, np.inf], [-2.0, -0.5], [-1.5, -1.0]])])
>>> pipe = make_pipeline(DiagramSelector(use=True), Landscape(num_landscapes=2, resolution=4))
>>> pipe.fit_transform(ds).shape
(2, 8)
"""

from __future__ import annotations

import numbers
import os
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin, clone
from sklearn.utils.validation import check_is_fitted

from ..diagrams import DiagramSet

try:  # the compiled ground floor; the numpy kernels below stand in for a source tree
    from .. import _core
except ImportError:  # pragma: no cover - depends on the build
    _core = None

__all__ = [
    "Landscape",
    "Silhouette",
    "PersistenceImage",
    "BettiCurve",
    "TopologicalVector",
    "DiagramSelector",
    "DiagramScaler",
    "Clamping",
]

_SQRT2 = np.sqrt(2.0)
# working arrays of the batch kernels hold about this many float64 values
_CHUNK_ELEMENTS = 1 << 16
# the C++ kernels (landscapes, silhouettes, persistence_images), or None: numpy kernels
_KERNELS = _core if hasattr(_core, "landscapes") else None
# below this many diagrams the C++ kernels run on one thread
_MIN_DIAGRAMS_PER_THREAD = 256


def _n_threads(n_diagrams: int) -> int:
    """Threads for a C++ batch of ``n_diagrams`` (the output does not depend on it)."""
    return int(max(1, min(os.cpu_count() or 1, n_diagrams // _MIN_DIAGRAMS_PER_THREAD)))


def _constant_weight(x):
    """The default weight of :class:`Silhouette` and :class:`PersistenceImage`: 1 for every point."""
    return 1.0


# ---------------------------------------------------------------------------------------------
# input handling
# ---------------------------------------------------------------------------------------------
def _as_flat(X: Any, who: str) -> tuple[np.ndarray, np.ndarray]:
    """Flat ``(N, 2)`` float64 pairs and ``(k + 1,)`` offsets of a DiagramSet or list of diagrams."""
    if isinstance(X, DiagramSet):
        pairs, offsets = X.pairs, X.offsets
    else:
        if isinstance(X, (str, bytes)) or X is None or not hasattr(X, "__len__"):
            raise TypeError(
                f"{who}: X must be a DiagramSet or a list of (m, 2) arrays, got {type(X).__name__}"
            )
        if isinstance(X, np.ndarray) and X.dtype != object and X.ndim != 3:
            raise ValueError(
                f"{who}: X must be a DiagramSet, a list of (m, 2) arrays or a (k, m, 2) array, "
                f"got an array of shape {X.shape}"
            )
        try:
            flat = DiagramSet.from_list(X)
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"{who}: {exc}") from None
        pairs, offsets = flat.pairs, flat.offsets
    # births finite, deaths finite or +inf: `> -inf` is False for nan and -inf alike
    if pairs.size and not (np.isfinite(pairs[:, 0]).all() and (pairs[:, 1] > -np.inf).all()):
        j = int(np.argmax(~np.isfinite(pairs[:, 0]) | ~(pairs[:, 1] > -np.inf)))
        g = int(np.searchsorted(offsets, j, side="right") - 1)
        raise ValueError(
            f"{who}: diagram {g} has the point {pairs[j].tolist()}; births must be finite "
            "and deaths finite or +inf (no nan)"
        )
    return np.ascontiguousarray(pairs), offsets


def _reject_infinite(pairs: np.ndarray, who: str) -> None:
    n_inf = int(np.count_nonzero(pairs[:, 1] == np.inf)) if pairs.size else 0
    if n_inf:
        raise ValueError(
            f"{who}: X has {n_inf} points with infinite death; {who} of such points are "
            "undefined (gudhi.representations returns nan). Drop them with "
            "DiagramSelector(use=True) (or DiagramSet.finite()), clamp them with "
            "DiagramScaler(use=True, scalers=[([1], Clamping(maximum=0.0))]), or compute the "
            "diagrams with essential='drop' or 'finite'"
        )


def _check_int(value: Any, name: str, who: str, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{who}: {name} must be an int >= {minimum}, got {value!r}")
    if value < minimum:
        raise ValueError(f"{who}: {name} must be an int >= {minimum}, got {value}")
    return int(value)


def _check_range(value: Any, length: int, name: str, who: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != (length,):
        shape = "?" if arr is None else arr.shape
        raise ValueError(
            f"{who}: {name} must be a sequence of {length} numbers (nan = learn it in fit), "
            f"got {value!r} (shape {shape})"
        )
    return arr


def _segment_index(offsets: np.ndarray) -> np.ndarray:
    return np.repeat(np.arange(offsets.size - 1, dtype=np.int64), np.diff(offsets))


def _padded_index(offsets: np.ndarray, rows: np.ndarray, width: int):
    """Flat pair index of the first ``width`` points of diagrams ``rows`` and the mask of the
    real ones: ``(len(rows), width)`` arrays (padding slots point at pair 0)."""
    sizes = offsets[rows + 1] - offsets[rows]
    cols = np.arange(width)
    mask = cols < sizes[:, None]
    idx = np.where(mask, offsets[rows][:, None] + cols, 0)
    return idx, mask


def _gather(values: np.ndarray, idx: np.ndarray, mask: np.ndarray, fill: float) -> np.ndarray:
    if values.size == 0:
        return np.full(idx.shape, fill)
    out = values.take(idx)
    out[~mask] = fill
    return out


def _pad(values: np.ndarray, offsets: np.ndarray, rows: np.ndarray, width: int, fill: float):
    """``(len(rows), width)`` array of the per-point values of diagrams ``rows``, padded."""
    idx, mask = _padded_index(offsets, rows, width)
    return _gather(values, idx, mask, fill)


def _grid_index(grid: np.ndarray, v: np.ndarray, side: str) -> np.ndarray:
    """``np.searchsorted(grid, v, side)`` for a sorted grid, by arithmetic when the grid is
    uniform (a linspace), corrected against the actual grid values, so exactly equal."""
    R = grid.size
    if R < 2 or not np.all(np.isfinite(grid)) or grid[-1] == grid[0] or v.size < 4 * R:
        return np.searchsorted(grid, v, side=side)
    step = (grid[-1] - grid[0]) / (R - 1)
    if np.max(np.abs(np.diff(grid) - step)) > 1e-6 * step:
        return np.searchsorted(grid, v, side=side)
    with np.errstate(invalid="ignore"):
        e = np.ceil((v - grid[0]) / step)
    np.clip(e, 0, R, out=e)
    e = e.astype(np.int64)
    ext = np.concatenate([[-np.inf], grid, [np.inf]])  # ext[i] = grid[i - 1]
    for _ in range(3):
        if side == "left":  # want grid[e-1] < v <= grid[e]
            lower = ext[e] >= v
            upper = ext[e + 1] < v
        else:  # want grid[e-1] <= v < grid[e]
            lower = (ext[e] > v) & (e > 0)
            upper = (ext[e + 1] <= v) & (e < R)
        if not (lower.any() or upper.any()):
            return e
        e = e - lower + upper
    return np.searchsorted(grid, v, side=side)


def _cumsum_rows(acc: np.ndarray) -> np.ndarray:
    """In-place cumulative sum down the rows of a C-contiguous ``(R, k)`` array (one vector add
    per row: numpy's ``cumsum(axis=0)`` walks each column with a large stride)."""
    for i in range(1, acc.shape[0]):
        np.add(acc[i], acc[i - 1], out=acc[i])
    return acc


def _grid_cumsum(positions, values, k: int, R: int, g: np.ndarray) -> np.ndarray:
    """``(R, k)`` prefix sums along the grid of ``values`` dropped at grid index ``positions``
    of each point's diagram ``g`` (a difference array; index R is past the grid)."""
    acc = np.bincount(positions * k + g, values, minlength=(R + 1) * k).reshape(R + 1, k)
    return _cumsum_rows(acc[:R])


def _size_chunks(sizes: np.ndarray, cost, minimum_width: int = 1, budget: int = _CHUNK_ELEMENTS):
    """Diagrams sorted by size, cut in chunks of about ``budget`` work, ``cost(width)`` being
    the work of one diagram padded to ``width`` points. Yields (rows, width)."""
    order = np.argsort(sizes, kind="stable")
    sorted_sizes = sizes[order]
    start, k = 0, order.size
    while start < k:
        width = max(int(sorted_sizes[min(start + 63, k - 1)]), minimum_width)
        step = max(1, budget // max(1, int(cost(width))))
        stop = min(k, start + step)
        width = max(int(sorted_sizes[stop - 1]), minimum_width)
        yield order[start:stop], width
        start = stop


def _point_weights(weight, points: np.ndarray) -> np.ndarray:
    if weight is _constant_weight:
        return np.ones(points.shape[0])
    if not callable(weight):
        raise TypeError(f"weight must be a function of a point [x, y], got {weight!r}")
    return np.fromiter((weight(p) for p in points), dtype=np.float64, count=points.shape[0])


# ---------------------------------------------------------------------------------------------
# sample grids (same rule as gudhi.representations)
# ---------------------------------------------------------------------------------------------
def _data_range(pairs: np.ndarray) -> tuple[float, float] | None:
    """``[min birth, max death]`` over finite coordinates (None when there are none)."""
    if pairs.shape[0] == 0:
        return None
    deaths = pairs[:, 1][np.isfinite(pairs[:, 1])]
    hi = deaths.max() if deaths.size else pairs[:, 0].max()
    return float(pairs[:, 0].min()), float(hi)


def _fit_grid(est, pairs: np.ndarray, who: str) -> None:
    resolution = _check_int(est.resolution, "resolution", who)
    sample_range = _check_range(est.sample_range, 2, "sample_range", who)
    if not isinstance(est.keep_endpoints, (bool, np.bool_)):
        raise TypeError(f"{who}: keep_endpoints must be True or False, got {est.keep_endpoints!r}")
    nan = np.isnan(sample_range)
    if not nan.any() and sample_range[0] > sample_range[1]:
        raise ValueError(
            f"{who}: sample_range must be [x_min, x_max] with x_min <= x_max, got "
            f"{sample_range.tolist()}"
        )
    n = resolution + (0 if est.keep_endpoints else int(nan.sum()))
    if nan.any():
        data = _data_range(pairs)
        if data is None:
            b = float(np.nanmax(np.append(sample_range, -np.inf)))
            fixed = np.array([b, b])
        else:
            fixed = np.where(nan, np.array(data), sample_range)
    else:
        fixed = sample_range
    if fixed[0] != fixed[1]:
        grid = np.linspace(fixed[0], fixed[1], n)
    else:
        grid = np.full(n, fixed[0])
    if not est.keep_endpoints:
        grid = grid[int(nan[0]) : grid.size - int(nan[1])]
    est.sample_range_ = fixed
    est.grid_ = grid


def _sorted_grid(grid: np.ndarray):
    """The grid in increasing order and the permutation back (None when already sorted)."""
    if grid.size < 2 or np.all(grid[1:] >= grid[:-1]):
        return grid, None
    order = np.argsort(grid, kind="stable")
    return grid[order], np.argsort(order)


def _call_single(est, attr: str, diag):
    if hasattr(est, attr):
        return est.transform([diag])[0]
    return clone(est).fit_transform([diag])[0]


# ---------------------------------------------------------------------------------------------
# batch kernels
# ---------------------------------------------------------------------------------------------
def _tent_dense(pairs, offsets, grid):
    """Reference-style evaluation of every tent at every grid point, for the rare grids with
    infinite values. Returns the per-diagram, per-grid-point list of tents (k, R, M)."""
    k = offsets.size - 1
    sizes = np.diff(offsets)
    m = int(sizes.max()) if k else 0
    rows = np.arange(k)
    mid = _pad((pairs[:, 0] + pairs[:, 1]) / 2.0, offsets, rows, m, 0.0)
    hgt = _pad((pairs[:, 1] - pairs[:, 0]) / 2.0, offsets, rows, m, -np.inf)
    with np.errstate(invalid="ignore"):
        return np.maximum(hgt[:, None, :] - np.abs(grid[None, :, None] - mid[:, None, :]), 0)


def _landscapes(pairs: np.ndarray, offsets: np.ndarray, grid: np.ndarray, K: int) -> np.ndarray:
    """``(k, K, R)`` landscapes (times sqrt 2) of finite diagrams on a sorted grid.

    At a grid point x, a point with midpoint c <= x has tent d - x, one with c > x has tent
    x - b. So the K largest tents are the merge of the K largest deaths among the points with
    c <= x (a prefix once points are sorted by c) and the K smallest births among the others
    (a suffix). Running top-K of a prefix is K cumulative maxima, so everything is a few
    numpy calls per chunk of diagrams, whatever their sizes.
    """
    k = offsets.size - 1
    R = grid.size
    out = np.zeros((k, K, R))
    if k == 0 or pairs.shape[0] == 0 or R == 0:
        return out
    if not np.all(np.isfinite(grid)):  # degenerate grid (fit on empty diagrams): reference path
        t = _tent_dense(pairs, offsets, grid)
        m = t.shape[2]
        if m < K:
            t = np.concatenate([t, np.zeros(t.shape[:2] + (K - m,))], axis=2)
        t = -np.sort(-t, axis=2)[:, :, :K]
        return np.transpose(t, (0, 2, 1)) * _SQRT2

    sizes = np.diff(offsets)
    b_all = pairs[:, 0] * _SQRT2
    d_all = pairs[:, 1] * _SQRT2
    x = grid * _SQRT2
    c_all = (pairs[:, 0] + pairs[:, 1]) / 2.0
    # number of points of each diagram with c <= grid[i]: bincount of the first grid index >= c
    q = _grid_index(grid, c_all, "left")
    for rows, width in _size_chunks(sizes, lambda w: 2 * R + 4 * K * (w + 1)):
        n = rows.size
        idx, mask = _padded_index(offsets, rows, width)
        cm = _gather(c_all, idx, mask, np.inf)
        order = np.argsort(cm, axis=1, kind="stable")
        idx = np.take_along_axis(idx, order, axis=1)
        mask = np.take_along_axis(mask, order, axis=1)
        bpad = _gather(b_all, idx, mask, np.inf)
        dpad = _gather(d_all, idx, mask, -np.inf)
        # prefix top-K of deaths: level r gets what level r-1 pushed down
        W = width + 1
        pref = np.empty((K, n, W))
        suf = np.empty((K, n, W))
        v = dpad
        for r in range(K):
            top = np.maximum.accumulate(v, axis=1)
            pref[r, :, 0] = -np.inf
            pref[r, :, 1:] = top
            if r + 1 < K:
                v = np.minimum(v, np.concatenate([np.full((n, 1), -np.inf), top[:, :-1]], axis=1))
        v = bpad[:, ::-1]
        for r in range(K):
            top = np.minimum.accumulate(v, axis=1)[:, ::-1]  # min over positions >= s
            suf[r, :, :width] = top
            suf[r, :, width] = np.inf
            if r + 1 < K:
                shifted = np.concatenate([np.full((n, 1), np.inf), top[:, ::-1][:, :-1]], axis=1)
                v = np.maximum(v, shifted)
        # prefix length p[g, i] = #{c <= grid[i]}
        qq = q[_gather_index(offsets, rows, sizes)]
        cnt = np.bincount(qq * n + np.repeat(np.arange(n), sizes[rows]), minlength=(R + 1) * n)
        p = _cumsum_rows(cnt.reshape(R + 1, n)[:R]).T  # (n, R) prefix lengths
        flat = (p + (np.arange(n) * W)[:, None]).ravel()
        A = [pref[r].ravel().take(flat).reshape(n, R) - x for r in range(K)]
        B = [x - suf[r].ravel().take(flat).reshape(n, R) for r in range(K)]
        res = out[rows]
        _merge_top(A, B, K, res)
        out[rows] = res
    return out


def _gather_index(offsets, rows, sizes):
    s = sizes[rows]
    total = int(s.sum())
    return np.repeat(offsets[rows], s) + np.arange(total) - np.repeat(np.cumsum(s) - s, s)


def _merge_top(A, B, K, res):
    """``res[:, r, :]`` = r-th largest of the union of two decreasing lists A, B, clipped at 0.

    C_r = max over i + j = r + 1 of min(A_{i-1}, B_{j-1}) with A_{-1} = B_{-1} = +inf.
    """
    with np.errstate(invalid="ignore"):
        for r in range(K):
            c = np.maximum(A[r], B[r])
            for i in range(r):
                np.maximum(c, np.minimum(A[i], B[r - 1 - i]), out=c)
            np.fmax(c, 0.0, out=res[:, r, :])


def _piecewise_linear_sums(pairs, offsets, grid, weights):
    """``(k, R)`` sums over points of ``w * max(tent(x), 0)`` on a sorted finite grid.

    Rising side, b < x < c: ``w x - w b``; falling side, c <= x < d: ``w d - w x``; the sums
    of ``w``, ``w b``, ``w d`` over the points on each side at each x are prefix sums of
    difference arrays. Cells where no point is active are set to exactly 0.
    """
    k = offsets.size - 1
    R = grid.size
    b, d = pairs[:, 0], pairs[:, 1]
    qb = _grid_index(grid, b, "right")  # first x > b
    qc = _grid_index(grid, (b + d) / 2.0, "left")  # first x >= c
    qd = _grid_index(grid, d, "left")  # first x >= d
    np.maximum(qc, qb, out=qc)  # empty ranges when death <= birth
    np.maximum(qd, qc, out=qd)
    g = np.tile(_segment_index(offsets), 3)
    pos = np.concatenate([qb, qc, qd])
    # slope: +w on (b, c), -w on [c, d); intercept: -w b on (b, c), +w d on [c, d)
    slope = _grid_cumsum(pos, np.concatenate([weights, -2.0 * weights, weights]), k, R, g)
    wb, wd = weights * b, weights * d
    total = _grid_cumsum(pos, np.concatenate([-wb, wb + wd, -wd]), k, R, g)
    total += slope * grid[:, None]
    n = b.size
    active = _grid_cumsum(np.concatenate([qb, qd]), np.repeat([1.0, -1.0], n), k, R, g[: 2 * n])
    total[active < 0.5] = 0.0
    return total.T


# ---------------------------------------------------------------------------------------------
# vectorizers
# ---------------------------------------------------------------------------------------------
class _Stateless:
    """For transformers that learn nothing: tells scikit-learn they need no fit, so a
    pipeline ending in one counts as fitted (``check_is_fitted`` looks for learned
    ``*_`` attributes otherwise)."""

    def __sklearn_tags__(self):  # scikit-learn >= 1.6
        tags = super().__sklearn_tags__()
        tags.requires_fit = False
        return tags

    def _more_tags(self):  # earlier versions
        return {"requires_fit": False, "stateless": True}


class Landscape(BaseEstimator, TransformerMixin):
    """Persistence landscapes (Bubenik 2015), sampled on a regular grid.

    The k-th landscape at x is the k-th largest tent ``max(min(x - b, d - x), 0)``
    over the points of the diagram; the output of each diagram is the
    ``num_landscapes`` landscapes, one after the other, each sampled at
    ``resolution`` points, times sqrt(2) (GUDHI's normalization).

    Parameters
    ----------
    num_landscapes : int, default 5
        Number of landscapes.
    resolution : int, default 100
        Number of sample points.
    sample_range : (float, float), default (nan, nan)
        ``[x_min, x_max]`` of the samples; a ``nan`` end is learned by ``fit``
        (min birth / max death of the training diagrams).
    keep_endpoints : bool, default False
        With a learned end, sample it too (where every landscape is 0);
        by default the learned ends are dropped, as GUDHI does.

    Attributes
    ----------
    sample_range_ : ndarray of shape (2,)
        The range used (learned ends filled in).
    grid_ : ndarray of shape (resolution,)
        The sample points.

    Notes
    -----
    Points at infinite death raise ``ValueError`` (GUDHI returns nan): drop them
    with :class:`DiagramSelector` or clamp them with :class:`DiagramScaler`.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.vectorize import Landscape
    >>> Landscape(num_landscapes=1, resolution=3).fit_transform([np.array([[0.0, 2.0]])])
    array([[0.70710678, 1.41421356, 0.70710678]])
    """

    def __init__(self, num_landscapes=5, resolution=100, sample_range=(np.nan, np.nan), *,
                 keep_endpoints=False):
        self.num_landscapes = num_landscapes
        self.resolution = resolution
        self.sample_range = sample_range
        self.keep_endpoints = keep_endpoints

    def fit(self, X, y=None):
        """Learn the sample grid (the ``nan`` ends of ``sample_range``) from ``X``."""
        _check_int(self.num_landscapes, "num_landscapes", "Landscape")
        pairs, _ = _as_flat(X, "Landscape")
        _reject_infinite(pairs, "Landscape")
        _fit_grid(self, pairs, "Landscape")
        return self

    def transform(self, X):
        """``(n_diagrams, num_landscapes * resolution)`` array of sampled landscapes."""
        check_is_fitted(self, "grid_")
        K = _check_int(self.num_landscapes, "num_landscapes", "Landscape")
        pairs, offsets = _as_flat(X, "Landscape")
        _reject_infinite(pairs, "Landscape")
        grid, back = _sorted_grid(self.grid_)
        k, R = offsets.size - 1, grid.size
        if _KERNELS is not None:
            out = _KERNELS.landscapes(pairs, offsets, grid, K, _n_threads(k))
            if back is None:
                return out
            out = out.reshape(k, K, R)
        else:
            out = _landscapes(pairs, offsets, grid, K)
        if back is not None:
            out = out[:, :, back]
        return out.reshape(k, K * R)

    def __call__(self, diag):
        """The landscapes of one diagram (fitted on it alone if not fitted)."""
        return _call_single(self, "grid_", diag)


class Silhouette(BaseEstimator, TransformerMixin):
    """Persistence silhouettes (Chazal et al. 2014): the ``weight``-weighted mean of the tents.

    Parameters
    ----------
    weight : callable, default constant 1
        Weight of a point ``[birth, death]`` (called once per point, as in
        GUDHI; the default constant weight takes a vectorized shortcut).
    resolution : int, default 100
        Number of sample points.
    sample_range : (float, float), default (nan, nan)
        ``[x_min, x_max]``; ``nan`` ends are learned by ``fit``.
    keep_endpoints : bool, default False
        See :class:`Landscape`.

    Attributes
    ----------
    sample_range_ : ndarray of shape (2,)
    grid_ : ndarray of shape (resolution,)

    Notes
    -----
    Each point only visits the samples inside its tent, ``[birth, death]``,
    so the work is the number of those visits plus one pass over the output
    (C++; without the extension, a numpy version with prefix sums along the
    grid). A diagram whose total weight is 0 (an empty one, say) gives zeros
    (GUDHI: zeros for empty diagrams, nan otherwise). Infinite deaths raise
    ``ValueError``.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.vectorize import Silhouette
    >>> Silhouette(resolution=3).fit_transform([np.array([[0.0, 2.0], [0.0, 2.0]])])
    array([[0.70710678, 1.41421356, 0.70710678]])
    """

    def __init__(self, weight=_constant_weight, resolution=100, sample_range=(np.nan, np.nan), *,
                 keep_endpoints=False):
        self.weight = weight
        self.resolution = resolution
        self.sample_range = sample_range
        self.keep_endpoints = keep_endpoints

    def fit(self, X, y=None):
        """Learn the sample grid (the ``nan`` ends of ``sample_range``) from ``X``."""
        pairs, _ = _as_flat(X, "Silhouette")
        _reject_infinite(pairs, "Silhouette")
        _fit_grid(self, pairs, "Silhouette")
        return self

    def transform(self, X):
        """``(n_diagrams, resolution)`` array of sampled silhouettes."""
        check_is_fitted(self, "grid_")
        pairs, offsets = _as_flat(X, "Silhouette")
        _reject_infinite(pairs, "Silhouette")
        k = offsets.size - 1
        w = _point_weights(self.weight, pairs)
        grid, back = _sorted_grid(self.grid_)
        if k == 0 or pairs.shape[0] == 0:
            return np.zeros((k, grid.size))
        if _KERNELS is not None:
            out = _KERNELS.silhouettes(pairs, offsets, w, grid, _n_threads(k))
            return out if back is None else out[:, back]
        totals = np.bincount(_segment_index(offsets), w, minlength=k)
        if np.all(np.isfinite(grid)):
            sums = _piecewise_linear_sums(pairs, offsets, grid, w)
        else:
            t = _tent_dense(pairs, offsets, grid)
            wpad = _pad(w, offsets, np.arange(k), t.shape[2], 0.0)
            sums = np.einsum("krm,km->kr", t, wpad)
        with np.errstate(divide="ignore", invalid="ignore"):
            out = np.where(totals[:, None] != 0, sums / totals[:, None], 0.0) * _SQRT2
        return out if back is None else out[:, back]

    def __call__(self, diag):
        """The silhouette of one diagram (fitted on it alone if not fitted)."""
        return _call_single(self, "grid_", diag)


class PersistenceImage(BaseEstimator, TransformerMixin):
    """Persistence images (Adams et al. 2017) in (birth, persistence) coordinates.

    Each point ``(b, p = d - b)`` spreads a Gaussian of standard deviation
    ``bandwidth`` and mass ``weight([b, p])``; the image is sampled on a
    ``resolution[0] x resolution[1]`` grid spanning ``im_range`` and
    flattened row by row (persistence rows, birth columns), as in GUDHI.

    Parameters
    ----------
    bandwidth : float, default 1.0
    weight : callable, default constant 1
        Weight of a point given as ``[birth, persistence]``.
    resolution : (int, int), default (20, 20)
    im_range : (float, float, float, float), default (nan, nan, nan, nan)
        ``[b_min, b_max, p_min, p_max]``; ``nan`` entries are learned by ``fit``.

    Attributes
    ----------
    im_range_ : ndarray of shape (4,)

    Notes
    -----
    Points at infinite death contribute nothing (their Gaussian sits at
    infinite persistence; GUDHI's ``transform`` agrees for a finite weight)
    and ``fit`` learns ranges from the finite points only (GUDHI raises).

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.vectorize import PersistenceImage
    >>> PersistenceImage(resolution=[2, 2], im_range=[0, 1, 0, 1]).fit_transform(
    ...     [np.array([[0.0, 1.0]])]).round(4)
    array([[0.0965, 0.0585, 0.1592, 0.0965]])
    """

    def __init__(self, bandwidth=1.0, weight=_constant_weight, resolution=(20, 20),
                 im_range=(np.nan, np.nan, np.nan, np.nan)):
        self.bandwidth = bandwidth
        self.weight = weight
        self.resolution = resolution
        self.im_range = im_range

    def _check(self):
        res = self.resolution
        if isinstance(res, (str, bytes)) or not hasattr(res, "__len__") or len(res) != 2:
            raise ValueError(f"PersistenceImage: resolution must be [n_x, n_y], got {res!r}")
        nx = _check_int(res[0], "resolution[0]", "PersistenceImage")
        ny = _check_int(res[1], "resolution[1]", "PersistenceImage")
        bw = self.bandwidth
        if isinstance(bw, bool) or not isinstance(bw, numbers.Real) or not (0 < bw < np.inf):
            raise ValueError(f"PersistenceImage: bandwidth must be a finite number > 0, got {bw!r}")
        return nx, ny, float(bw)

    def fit(self, X, y=None):
        """Learn the ``nan`` entries of ``im_range`` from the finite points of ``X``."""
        self._check()
        im_range = _check_range(self.im_range, 4, "im_range", "PersistenceImage")
        pairs, _ = _as_flat(X, "PersistenceImage")
        finite = np.isfinite(pairs[:, 1])
        fin = pairs if finite.all() else pairs[finite]
        if np.isnan(im_range).any() and fin.shape[0]:
            pers = fin[:, 1] - fin[:, 0]
            data = np.array([fin[:, 0].min(), fin[:, 0].max(), pers.min(), pers.max()])
            im_range = np.where(np.isnan(im_range), data, im_range)
        self.im_range_ = im_range
        return self

    def transform(self, X):
        """``(n_diagrams, resolution[0] * resolution[1])`` array of images."""
        check_is_fitted(self, "im_range_")
        nx, ny, bw = self._check()
        pairs, offsets = _as_flat(X, "PersistenceImage")
        k = offsets.size - 1
        if pairs.shape[0] == 0:
            return np.zeros((k, ny * nx))
        xs = np.linspace(self.im_range_[0], self.im_range_[1], nx)
        ys = np.linspace(self.im_range_[2], self.im_range_[3], ny)
        finite = np.isfinite(pairs[:, 1])
        if self.weight is _constant_weight:
            w = finite.astype(np.float64)
        else:
            w = np.zeros(pairs.shape[0])
            fin = pairs[finite]
            bp = np.column_stack([fin[:, 0], fin[:, 1] - fin[:, 0]])
            w[finite] = _point_weights(self.weight, bp)
        if _KERNELS is not None:  # the kernel skips the points at infinite death itself
            return _KERNELS.persistence_images(pairs, offsets, w, xs, ys, bw, _n_threads(k))
        out = np.zeros((k, ny, nx))
        bp = np.column_stack([pairs[:, 0], pairs[:, 1] - pairs[:, 0]])
        bp[~finite, 1] = 0.0
        w /= 2.0 * np.pi * bw * bw
        inv = -1.0 / (2.0 * bw * bw)
        sizes = np.diff(offsets)
        for rows, width in _size_chunks(sizes, lambda m: m * (nx + ny) + nx * ny):
            b = _pad(bp[:, 0], offsets, rows, width, 0.0)
            p = _pad(bp[:, 1], offsets, rows, width, 0.0)
            ww = _pad(w, offsets, rows, width, 0.0)
            gx = np.exp(np.square(b[:, :, None] - xs) * inv)  # (n, m, nx)
            gy = np.exp(np.square(p[:, None, :] - ys[:, None]) * inv)  # (n, ny, m)
            gy *= ww[:, None, :]
            out[rows] = np.matmul(gy, gx)
        return out.reshape(k, ny * nx)

    def __call__(self, diag):
        """The image of one diagram (fitted on it alone if not fitted)."""
        return _call_single(self, "im_range_", diag)


class BettiCurve(BaseEstimator, TransformerMixin):
    """Betti curves: the number of points with ``birth <= x < death`` at each sample x.

    Parameters
    ----------
    resolution : int or None, default 100
        Number of samples; ``None`` gives the exact curve on the grid of every
        birth and death seen in ``fit`` (plus ``-inf``).
    sample_range : (float, float), default (nan, nan)
        ``[x_min, x_max]``; ``nan`` ends are learned by ``fit``.
    predefined_grid : ndarray or None, default None
        Sample points to use as they are (non-decreasing; infinities allowed).
    keep_endpoints : bool, default False
        See :class:`Landscape`.

    Attributes
    ----------
    grid_ : ndarray
        The sample points.

    Notes
    -----
    Values are ``#{birth <= x} - #{death <= x}``, GUDHI's count, so a point at
    infinite death is counted from its birth on; ``fit`` learns the range from
    the finite coordinates. Integer output.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.vectorize import BettiCurve
    >>> BettiCurve(predefined_grid=np.array([0.0, 1.0, 2.0, 3.0])).fit_transform(
    ...     [np.array([[0.0, 2.0], [1.0, np.inf]])])
    array([[1, 2, 1, 1]])
    """

    def __init__(self, resolution=100, sample_range=(np.nan, np.nan), predefined_grid=None, *,
                 keep_endpoints=False):
        self.resolution = resolution
        self.sample_range = sample_range
        self.predefined_grid = predefined_grid
        self.keep_endpoints = keep_endpoints

    def fit(self, X, y=None):
        """Learn the sample grid from ``X`` (unless ``predefined_grid`` is given)."""
        pairs, _ = _as_flat(X, "BettiCurve")
        if self.predefined_grid is not None:
            grid = self.predefined_grid
            if not isinstance(grid, np.ndarray) or grid.ndim != 1:
                raise ValueError(
                    f"BettiCurve: predefined_grid must be a 1-D numpy array or None, got {grid!r}"
                )
            grid = grid.astype(np.float64)
            if np.isnan(grid).any() or np.any(grid[1:] < grid[:-1]):
                raise ValueError("BettiCurve: predefined_grid must be sorted increasingly, without nan")
            self.grid_ = grid
        elif self.resolution is None:
            self.grid_ = np.unique(np.concatenate([pairs.ravel(), [-np.inf]]))
        else:
            _fit_grid(self, pairs, "BettiCurve")
        return self

    def transform(self, X):
        """``(n_diagrams, len(grid_))`` int array of Betti numbers."""
        check_is_fitted(self, "grid_")
        pairs, offsets = _as_flat(X, "BettiCurve")
        k = offsets.size - 1
        grid, back = _sorted_grid(self.grid_)
        R = grid.size
        if k == 0 or pairs.shape[0] == 0:
            return np.zeros((k, R), dtype=int)
        ib = _grid_index(grid, pairs[:, 0], "left")  # first x >= birth
        idd = _grid_index(grid, pairs[:, 1], "left")  # first x >= death
        g = _segment_index(offsets)
        idx = np.concatenate([ib * k + g, idd * k + g])
        sign = np.ones(idx.size)
        sign[ib.size:] = -1.0
        acc = np.bincount(idx, sign, minlength=(R + 1) * k)  # exact: small integers
        out = np.rint(_cumsum_rows(acc.reshape(R + 1, k)[:R]).T).astype(int)
        return out if back is None else out[:, back]

    def __call__(self, diag):
        """The Betti curve of one diagram (fitted on it alone if not fitted)."""
        return _call_single(self, "grid_", diag)


def _pair_values(b, d, h, T):
    """Top-``T`` pair values (decreasing, 0 for missing) of padded rows (padding h = -inf)."""
    width = b.shape[1]
    iu, ju = np.triu_indices(width, 1)
    with np.errstate(invalid="ignore"):  # inf - inf between two essential deaths
        val = np.fmax(np.abs(b[:, iu] - b[:, ju]), np.abs(d[:, iu] - d[:, ju]))
    np.minimum(val, np.minimum(h[:, iu], h[:, ju]), out=val)
    keep = min(T, val.shape[1])
    if keep < val.shape[1]:
        val = np.partition(val, val.shape[1] - keep, axis=1)[:, val.shape[1] - keep :]
    val = -np.sort(-val, axis=1)
    val[val == -np.inf] = 0.0
    return val


class TopologicalVector(_Stateless, TransformerMixin, BaseEstimator):
    """The sorted-distance signature of Carriere, Oudot and Ovsjanikov (SGP 2015).

    For every pair of distinct points p, q of a diagram,
    ``m(p, q) = min(||p - q||_inf, pers(p) / 2, pers(q) / 2)`` with
    ``pers = death - birth``; the values are sorted decreasingly and the first
    ``threshold`` kept, zero padded.

    Parameters
    ----------
    threshold : int, default 10
        Length of the vector; ``-1`` uses the largest number of points of a
        diagram of ``X`` (GUDHI's rule).

    Notes
    -----
    GUDHI 3.13's ``TopologicalVector`` computes ``min(||p_i - p_j||_inf,
    pers(p_j) / 2)`` for ``i < j`` in the order the points are given (its
    ``np.minimum(pers, pers.T)`` of a 1-D array does nothing), so its output
    depends on the order of the points: for ``[(0, 1), (0, 10)]`` it gives 5.0,
    and 0.5 for the same points reversed. This class follows the definition
    (0.5 either way). Infinite deaths are read in the extended reals: an
    essential point is at infinite distance from the diagonal and from every
    finite point, so the pair (essential, q) scores ``pers(q) / 2`` and two
    essential points score ``|b_p - b_q|`` (GUDHI raises).

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.vectorize import TopologicalVector
    >>> TopologicalVector(threshold=3).fit_transform([np.array([[0.0, 1.0], [0.0, 10.0]])])
    array([[0.5, 0. , 0. ]])
    """

    def __init__(self, threshold=10):
        self.threshold = threshold

    def fit(self, X, y=None):
        """Check the parameters and ``X``; nothing is learned."""
        self._threshold(np.zeros(1, dtype=np.int64))
        _as_flat(X, "TopologicalVector")
        return self

    def _threshold(self, offsets):
        t = self.threshold
        if isinstance(t, bool) or not isinstance(t, numbers.Integral) or (t < 1 and t != -1):
            raise ValueError(f"TopologicalVector: threshold must be an int >= 1 or -1, got {t!r}")
        if t == -1:
            return int(np.diff(offsets).max()) if offsets.size > 1 else 0
        return int(t)

    def transform(self, X):
        """``(n_diagrams, threshold)`` array of sorted pair values."""
        pairs, offsets = _as_flat(X, "TopologicalVector")
        T = self._threshold(offsets)
        k = offsets.size - 1
        out = np.zeros((k, T))
        if T == 0 or pairs.shape[0] == 0:
            return out
        half = (pairs[:, 1] - pairs[:, 0]) / 2.0
        sizes = np.diff(offsets)
        # Exact pruning: a pair's value is at most min(h_p, h_q), h = pers / 2. Among the L
        # points of largest h, if the T-th largest pair value v is >= h of the (L+1)-th point,
        # no pair involving a later point can beat v, and the top T are found among the L.
        L0 = max(2, int(np.ceil((1 + np.sqrt(1 + 8 * T)) / 2)) + 3)
        for rows, width in _size_chunks(sizes, lambda m: 4 * m + 2 * min(m, L0) ** 2,
                                        minimum_width=2, budget=4 * _CHUNK_ELEMENTS):
            idx, mask = _padded_index(offsets, rows, width)
            h = _gather(half, idx, mask, -np.inf)
            order = np.argsort(-h, axis=1, kind="stable")
            h = np.take_along_axis(h, order, axis=1)
            idx = np.take_along_axis(idx, order, axis=1)
            b = pairs[:, 0].take(idx)
            d = pairs[:, 1].take(idx)
            todo = np.arange(rows.size)
            L = L0
            while todo.size:
                L = min(L, width)
                vals = _pair_values(b[todo, :L], d[todo, :L], h[todo, :L], T)
                if L < width:
                    ok = vals[:, -1] >= h[todo, L] if vals.shape[1] == T else h[todo, L] == -np.inf
                else:
                    ok = np.ones(todo.size, dtype=bool)
                done = todo[ok]
                out[rows[done], : vals.shape[1]] = vals[ok]
                todo = todo[~ok]
                L *= 2
        return out

    def __call__(self, diag):
        """The vector of one diagram."""
        return self.transform([diag])[0]


# ---------------------------------------------------------------------------------------------
# preprocessing
# ---------------------------------------------------------------------------------------------
class DiagramSelector(_Stateless, TransformerMixin, BaseEstimator):
    """Keep the finite points (death < ``limit``) or the essential ones (death >= ``limit``).

    Same parameters and behaviour as ``gudhi.representations.DiagramSelector``:
    with ``use=False`` (the default!) it passes ``X`` through unchanged;
    ``point_type="essential"`` returns the births of the essential points as
    a list of ``(m, 1)`` arrays. ``point_type="finite"`` returns a
    :class:`~geodesic_tda.DiagramSet` (basepoints kept) for a DiagramSet and
    a list of arrays for a list.

    Parameters
    ----------
    use : bool, default False
    limit : float, default inf
    point_type : {"finite", "essential"}, default "finite"

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda import DiagramSet
    >>> from geodesic_tda.vectorize import DiagramSelector
    >>> ds = DiagramSet.from_list([np.array([[-2.0, np.inf], [-1.5, -1.0]])])
    >>> DiagramSelector(use=True).fit_transform(ds)[0]
    array([[-1.5, -1. ]])
    """

    def __init__(self, use=False, limit=np.inf, point_type="finite"):
        self.use = use
        self.limit = limit
        self.point_type = point_type

    def fit(self, X, y=None):
        """Check the parameters; nothing is learned."""
        self._check()
        return self

    def _check(self):
        if self.point_type not in ("finite", "essential"):
            raise ValueError(
                f"DiagramSelector: point_type must be 'finite' or 'essential', got {self.point_type!r}"
            )
        if isinstance(self.limit, bool) or not isinstance(self.limit, numbers.Real):
            raise TypeError(f"DiagramSelector: limit must be a number, got {self.limit!r}")

    def transform(self, X):
        """The selected points of every diagram."""
        self._check()
        if not self.use:
            return X
        pairs, offsets = _as_flat(X, "DiagramSelector")
        keep = pairs[:, 1] < self.limit
        if self.point_type == "essential":
            keep = ~keep
        k = offsets.size - 1
        counts = np.bincount(_segment_index(offsets)[keep], minlength=k)
        new_offsets = np.zeros(k + 1, dtype=np.int64)
        np.cumsum(counts, out=new_offsets[1:])
        kept = pairs[keep]
        if self.point_type == "essential":  # gudhi: births only; an empty diagram as it is
            births = kept[:, :1]
            return [births[new_offsets[i] : new_offsets[i + 1]] if offsets[i + 1] > offsets[i]
                    else np.empty((0, 2)) for i in range(k)]
        if isinstance(X, DiagramSet):
            return DiagramSet(kept, new_offsets, X.basepoints, X.metadata)
        return [kept[new_offsets[i] : new_offsets[i + 1]] for i in range(k)]

    def __call__(self, diag):
        """The selected points of one diagram."""
        return self.transform([diag])[0]


class Clamping(_Stateless, TransformerMixin, BaseEstimator):
    """Clip values into ``[minimum, maximum]``: a scaler for :class:`DiagramScaler`.

    ``DiagramScaler(use=True, scalers=[([1], Clamping(maximum=0.0))])`` turns
    every ``(b, inf)`` of an engine diagram into ``(b, 0)``, 0 being the
    largest value of ``f = -d_x``.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.vectorize import Clamping
    >>> Clamping(maximum=0.0).fit_transform(np.array([[-1.0], [np.inf]])).ravel()
    array([-1.,  0.])
    """

    def __init__(self, minimum=-np.inf, maximum=np.inf):
        self.minimum = minimum
        self.maximum = maximum

    def fit(self, X, y=None):
        """Nothing to learn."""
        return self

    def transform(self, X):
        """``X`` clipped into ``[minimum, maximum]``."""
        return np.clip(X, self.minimum, self.maximum)


class DiagramScaler(BaseEstimator, TransformerMixin):
    """Apply scalers (scikit-learn ones, or :class:`Clamping`) to diagram coordinates.

    Same parameters as ``gudhi.representations.DiagramScaler``: ``scalers`` is
    a list of ``(coordinates, scaler)``; each scaler is fitted on all the
    values of its coordinates over all diagrams, then applied to each
    coordinate. Unlike GUDHI, the scalers given are not modified: fitted
    clones are kept in ``scalers_``. A DiagramSet in gives a DiagramSet out.

    Parameters
    ----------
    use : bool, default False
        Whether to do anything (GUDHI's default is to pass through).
    scalers : list of (list of int, scaler), default ()

    Attributes
    ----------
    scalers_ : list of (list of int, fitted scaler)

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.vectorize import Clamping, DiagramScaler
    >>> s = DiagramScaler(use=True, scalers=[([1], Clamping(maximum=0.0))])
    >>> s.fit_transform([np.array([[-2.0, np.inf], [-1.5, -1.0]])])[0]
    array([[-2. ,  0. ],
           [-1.5, -1. ]])
    """

    def __init__(self, use=False, scalers=()):
        self.use = use
        self.scalers = scalers

    def _checked_scalers(self):
        out = []
        for item in self.scalers:
            if not (isinstance(item, (tuple, list)) and len(item) == 2 and hasattr(item[1], "transform")):
                raise ValueError(
                    f"DiagramScaler: scalers must be a list of (coordinates, scaler) pairs, got {item!r}"
                )
            idx = list(item[0]) if hasattr(item[0], "__iter__") else [item[0]]
            if any(isinstance(i, bool) or i not in (0, 1) for i in idx):
                raise ValueError(f"DiagramScaler: coordinates must be 0 and/or 1, got {item[0]!r}")
            out.append((idx, item[1]))
        return out

    def fit(self, X, y=None):
        """Fit a clone of each scaler on its coordinates of all the points of ``X``."""
        scalers = self._checked_scalers()
        self.scalers_ = []
        if self.use:
            pairs, _ = _as_flat(X, "DiagramScaler")
            for idx, scaler in scalers:
                s = clone(scaler, safe=False)
                s.fit(np.reshape(pairs[:, idx], (-1, 1)))
                self.scalers_.append((idx, s))
        return self

    def transform(self, X):
        """Scaled copies of the diagrams (``X`` itself when ``use=False``)."""
        check_is_fitted(self, "scalers_")
        if not self.use:
            return X
        pairs, offsets = _as_flat(X, "DiagramScaler")
        pairs = pairs.copy()
        if pairs.shape[0]:
            for idx, scaler in self.scalers_:
                for i in idx:
                    pairs[:, i] = np.ravel(scaler.transform(pairs[:, i].reshape(-1, 1)))
        if isinstance(X, DiagramSet):
            return DiagramSet(pairs, offsets, X.basepoints, X.metadata)
        return [pairs[offsets[i] : offsets[i + 1]] for i in range(offsets.size - 1)]

    def __call__(self, diag):
        """The scaled diagram (fitted on it alone if not fitted)."""
        return _call_single(self, "scalers_", diag)
