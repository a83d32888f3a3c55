"""Betti curves: how many points of a diagram are alive at each sample."""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils.validation import check_is_fitted

from .batch import (
    as_flat,
    call_single,
    cumsum_rows,
    fit_grid,
    grid_index,
    segment_index,
    sorted_grid,
)

__all__ = ["BettiCurve"]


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
        pairs, _ = as_flat(X, "BettiCurve")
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
            fit_grid(self, pairs, "BettiCurve")
        return self

    def transform(self, X):
        """``(n_diagrams, len(grid_))`` int array of Betti numbers."""
        check_is_fitted(self, "grid_")
        pairs, offsets = as_flat(X, "BettiCurve")
        k = offsets.size - 1
        grid, back = sorted_grid(self.grid_)
        R = grid.size
        if k == 0 or pairs.shape[0] == 0:
            return np.zeros((k, R), dtype=int)
        ib = grid_index(grid, pairs[:, 0], "left")  # first x >= birth
        idd = grid_index(grid, pairs[:, 1], "left")  # first x >= death
        g = segment_index(offsets)
        idx = np.concatenate([ib * k + g, idd * k + g])
        sign = np.ones(idx.size)
        sign[ib.size:] = -1.0
        acc = np.bincount(idx, sign, minlength=(R + 1) * k)  # exact: small integers
        out = np.rint(cumsum_rows(acc.reshape(R + 1, k)[:R]).T).astype(int)
        return out if back is None else out[:, back]

    def __call__(self, diag):
        """The Betti curve of one diagram (fitted on it alone if not fitted)."""
        return call_single(self, "grid_", diag)
