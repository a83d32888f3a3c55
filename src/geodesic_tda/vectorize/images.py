"""Persistence images: Gaussians at the points of a diagram, in (birth, persistence) coordinates."""

from __future__ import annotations

import numbers

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils.validation import check_is_fitted

from .batch import (
    as_flat,
    call_single,
    check_int,
    check_range,
    constant_weight,
    cpp_kernels,
    n_threads,
    pad,
    point_weights,
    size_chunks,
)

__all__ = ["PersistenceImage"]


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

    def __init__(self, bandwidth=1.0, weight=constant_weight, resolution=(20, 20),
                 im_range=(np.nan, np.nan, np.nan, np.nan)):
        self.bandwidth = bandwidth
        self.weight = weight
        self.resolution = resolution
        self.im_range = im_range

    def _check(self):
        res = self.resolution
        if isinstance(res, (str, bytes)) or not hasattr(res, "__len__") or len(res) != 2:
            raise ValueError(f"PersistenceImage: resolution must be [n_x, n_y], got {res!r}")
        nx = check_int(res[0], "resolution[0]", "PersistenceImage")
        ny = check_int(res[1], "resolution[1]", "PersistenceImage")
        bw = self.bandwidth
        if isinstance(bw, bool) or not isinstance(bw, numbers.Real) or not (0 < bw < np.inf):
            raise ValueError(f"PersistenceImage: bandwidth must be a finite number > 0, got {bw!r}")
        return nx, ny, float(bw)

    def fit(self, X, y=None):
        """Learn the ``nan`` entries of ``im_range`` from the finite points of ``X``."""
        self._check()
        im_range = check_range(self.im_range, 4, "im_range", "PersistenceImage")
        pairs, _ = as_flat(X, "PersistenceImage")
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
        pairs, offsets = as_flat(X, "PersistenceImage")
        k = offsets.size - 1
        if pairs.shape[0] == 0:
            return np.zeros((k, ny * nx))
        xs = np.linspace(self.im_range_[0], self.im_range_[1], nx)
        ys = np.linspace(self.im_range_[2], self.im_range_[3], ny)
        finite = np.isfinite(pairs[:, 1])
        if self.weight is constant_weight:
            w = finite.astype(np.float64)
        else:
            w = np.zeros(pairs.shape[0])
            fin = pairs[finite]
            bp = np.column_stack([fin[:, 0], fin[:, 1] - fin[:, 0]])
            w[finite] = point_weights(self.weight, bp)
        kernels = cpp_kernels()
        if kernels is not None:  # the kernel skips the points at infinite death itself
            return kernels.persistence_images(pairs, offsets, w, xs, ys, bw, n_threads(k))
        out = np.zeros((k, ny, nx))
        bp = np.column_stack([pairs[:, 0], pairs[:, 1] - pairs[:, 0]])
        bp[~finite, 1] = 0.0
        w /= 2.0 * np.pi * bw * bw
        inv = -1.0 / (2.0 * bw * bw)
        sizes = np.diff(offsets)
        for rows, width in size_chunks(sizes, lambda m: m * (nx + ny) + nx * ny):
            b = pad(bp[:, 0], offsets, rows, width, 0.0)
            p = pad(bp[:, 1], offsets, rows, width, 0.0)
            ww = pad(w, offsets, rows, width, 0.0)
            gx = np.exp(np.square(b[:, :, None] - xs) * inv)  # (n, m, nx)
            gy = np.exp(np.square(p[:, None, :] - ys[:, None]) * inv)  # (n, ny, m)
            gy *= ww[:, None, :]
            out[rows] = np.matmul(gy, gx)
        return out.reshape(k, ny * nx)

    def __call__(self, diag):
        """The image of one diagram (fitted on it alone if not fitted)."""
        return call_single(self, "im_range_", diag)
