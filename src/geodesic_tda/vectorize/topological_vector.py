"""The topological vector of Carriere, Oudot and Ovsjanikov (SGP 2015): sorted pair values."""

from __future__ import annotations

import numbers

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin

from .batch import CHUNK_ELEMENTS, Stateless, as_flat, gather, padded_index, size_chunks

__all__ = ["TopologicalVector"]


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


class TopologicalVector(Stateless, TransformerMixin, BaseEstimator):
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
        as_flat(X, "TopologicalVector")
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
        pairs, offsets = as_flat(X, "TopologicalVector")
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
        for rows, width in size_chunks(sizes, lambda m: 4 * m + 2 * min(m, L0) ** 2,
                                        minimum_width=2, budget=4 * CHUNK_ELEMENTS):
            idx, mask = padded_index(offsets, rows, width)
            h = gather(half, idx, mask, -np.inf)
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
