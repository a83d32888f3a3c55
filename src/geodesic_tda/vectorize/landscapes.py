"""Persistence landscapes and silhouettes: the tent functions of a diagram, on a grid.

:class:`Landscape` keeps the k largest tents at each sample, :class:`Silhouette` their
weighted mean; both run the C++ kernels of ``geodesic_tda._core`` when built, else the
numpy kernels here (a running top-K over points sorted by midpoint; prefix sums of
difference arrays along the grid).
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils.validation import check_is_fitted

from .batch import (
    as_flat,
    call_single,
    check_int,
    constant_weight,
    cpp_kernels,
    cumsum_rows,
    fit_grid,
    gather,
    grid_index,
    n_threads,
    pad,
    padded_index,
    point_weights,
    reject_infinite,
    segment_index,
    size_chunks,
    sorted_grid,
)

__all__ = ["Landscape", "Silhouette"]

_SQRT2 = np.sqrt(2.0)


def _grid_cumsum(positions, values, k: int, R: int, g: np.ndarray) -> np.ndarray:
    """``(R, k)`` prefix sums along the grid of ``values`` dropped at grid index ``positions``
    of each point's diagram ``g`` (a difference array; index R is past the grid)."""
    acc = np.bincount(positions * k + g, values, minlength=(R + 1) * k).reshape(R + 1, k)
    return cumsum_rows(acc[:R])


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
    mid = pad((pairs[:, 0] + pairs[:, 1]) / 2.0, offsets, rows, m, 0.0)
    hgt = pad((pairs[:, 1] - pairs[:, 0]) / 2.0, offsets, rows, m, -np.inf)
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
    q = grid_index(grid, c_all, "left")
    for rows, width in size_chunks(sizes, lambda w: 2 * R + 4 * K * (w + 1)):
        n = rows.size
        idx, mask = padded_index(offsets, rows, width)
        cm = gather(c_all, idx, mask, np.inf)
        order = np.argsort(cm, axis=1, kind="stable")
        idx = np.take_along_axis(idx, order, axis=1)
        mask = np.take_along_axis(mask, order, axis=1)
        bpad = gather(b_all, idx, mask, np.inf)
        dpad = gather(d_all, idx, mask, -np.inf)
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
        p = cumsum_rows(cnt.reshape(R + 1, n)[:R]).T  # (n, R) prefix lengths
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
    qb = grid_index(grid, b, "right")  # first x > b
    qc = grid_index(grid, (b + d) / 2.0, "left")  # first x >= c
    qd = grid_index(grid, d, "left")  # first x >= d
    np.maximum(qc, qb, out=qc)  # empty ranges when death <= birth
    np.maximum(qd, qc, out=qd)
    g = np.tile(segment_index(offsets), 3)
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
        check_int(self.num_landscapes, "num_landscapes", "Landscape")
        pairs, _ = as_flat(X, "Landscape")
        reject_infinite(pairs, "Landscape")
        fit_grid(self, pairs, "Landscape")
        return self

    def transform(self, X):
        """``(n_diagrams, num_landscapes * resolution)`` array of sampled landscapes."""
        check_is_fitted(self, "grid_")
        K = check_int(self.num_landscapes, "num_landscapes", "Landscape")
        pairs, offsets = as_flat(X, "Landscape")
        reject_infinite(pairs, "Landscape")
        grid, back = sorted_grid(self.grid_)
        k, R = offsets.size - 1, grid.size
        kernels = cpp_kernels()
        if kernels is not None:
            out = kernels.landscapes(pairs, offsets, grid, K, n_threads(k))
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
        return call_single(self, "grid_", diag)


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

    def __init__(self, weight=constant_weight, resolution=100, sample_range=(np.nan, np.nan), *,
                 keep_endpoints=False):
        self.weight = weight
        self.resolution = resolution
        self.sample_range = sample_range
        self.keep_endpoints = keep_endpoints

    def fit(self, X, y=None):
        """Learn the sample grid (the ``nan`` ends of ``sample_range``) from ``X``."""
        pairs, _ = as_flat(X, "Silhouette")
        reject_infinite(pairs, "Silhouette")
        fit_grid(self, pairs, "Silhouette")
        return self

    def transform(self, X):
        """``(n_diagrams, resolution)`` array of sampled silhouettes."""
        check_is_fitted(self, "grid_")
        pairs, offsets = as_flat(X, "Silhouette")
        reject_infinite(pairs, "Silhouette")
        k = offsets.size - 1
        w = point_weights(self.weight, pairs)
        grid, back = sorted_grid(self.grid_)
        if k == 0 or pairs.shape[0] == 0:
            return np.zeros((k, grid.size))
        kernels = cpp_kernels()
        if kernels is not None:
            out = kernels.silhouettes(pairs, offsets, w, grid, n_threads(k))
            return out if back is None else out[:, back]
        totals = np.bincount(segment_index(offsets), w, minlength=k)
        if np.all(np.isfinite(grid)):
            sums = _piecewise_linear_sums(pairs, offsets, grid, w)
        else:
            t = _tent_dense(pairs, offsets, grid)
            wpad = pad(w, offsets, np.arange(k), t.shape[2], 0.0)
            sums = np.einsum("krm,km->kr", t, wpad)
        with np.errstate(divide="ignore", invalid="ignore"):
            out = np.where(totals[:, None] != 0, sums / totals[:, None], 0.0) * _SQRT2
        return out if back is None else out[:, back]

    def __call__(self, diag):
        """The silhouette of one diagram (fitted on it alone if not fitted)."""
        return call_single(self, "grid_", diag)
