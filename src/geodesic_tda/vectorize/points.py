"""The most persistent points of each diagram as a fixed-length vector (:class:`PersistentPoints`):
a direct reading of the geodesic signature that tree ensembles use well."""

from __future__ import annotations

import numbers

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin

from .batch import Stateless, as_flat

__all__ = ["PersistentPoints"]


def _diagram_rank(index: np.ndarray, key: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Order of points by (diagram, key decreasing) and each point's rank in its diagram."""
    order = np.lexsort((-key, index))
    idx = index[order]
    starts = np.searchsorted(idx, np.arange(k))
    return order, np.arange(idx.size) - starts[idx]


class PersistentPoints(Stateless, TransformerMixin, BaseEstimator):
    """The most persistent points of each diagram, as a fixed-length vector.

    For each diagram: the births of its essential points (``death = inf``;
    ``n_essential`` of them, by increasing birth, zero padded), then the
    ``n_points`` finite points of largest persistence, by decreasing
    persistence, each as ``(birth, death)``, padded with ``(0, 0)``. For the
    geodesic signature ``f = -d_x`` the first value is minus the geodesic
    eccentricity of the basepoint and each finite point is minus the distance
    to an extremity of the shape and minus the distance to where its branch
    joins the rest, a direct reading of the diagram that tree ensembles use
    well. ``(0, 0)`` is a point on the diagonal at the basepoint's value, the
    natural "no point". With ``relative=True`` the same values divided by the
    first essential birth are appended (scale-free per diagram).

    Parameters
    ----------
    n_points : int, default 10
    n_essential : int, default 1
        Essential births to keep (0 for none).
    relative : bool, default False

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.vectorize import DiagramSelector
    >>> from geodesic_tda.vectorize import PersistentPoints
    >>> d = np.array([[-4.0, np.inf], [-3.0, -2.5], [-3.5, -1.0]])
    >>> PersistentPoints(n_points=3).fit_transform([d])
    array([[-4. , -3.5, -1. , -3. , -2.5,  0. ,  0. ]])
    """

    def __init__(self, n_points=10, n_essential=1, relative=False):
        self.n_points = n_points
        self.n_essential = n_essential
        self.relative = relative

    def _check(self):
        for name, low in (("n_points", 1), ("n_essential", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Integral) or v < low:
                raise ValueError(f"PersistentPoints: {name} must be an int >= {low}, got {v!r}")
        if not isinstance(self.relative, (bool, np.bool_)):
            raise TypeError(f"PersistentPoints: relative must be True or False, got {self.relative!r}")

    def fit(self, X, y=None):
        """Check the parameters; nothing is learned."""
        self._check()
        as_flat(X, "PersistentPoints")
        return self

    def transform(self, X):
        """``(n_diagrams, n_essential + 2 * n_points)`` array (twice that with ``relative``)."""
        self._check()
        pairs, offsets = as_flat(X, "PersistentPoints")
        k = offsets.size - 1
        E, K = int(self.n_essential), int(self.n_points)
        index = np.repeat(np.arange(k), np.diff(offsets))
        ess = ~np.isfinite(pairs[:, 1])
        out_e = np.zeros((k, E))
        if E and ess.any():
            order, rank = _diagram_rank(index[ess], -pairs[ess, 0], k)
            keep = rank < E
            out_e[index[ess][order][keep], rank[keep]] = pairs[ess, 0][order][keep]
        fin = ~ess
        out_p = np.zeros((k, K, 2))
        if fin.any():
            p = pairs[fin]
            order, rank = _diagram_rank(index[fin], p[:, 1] - p[:, 0], k)
            keep = rank < K
            out_p[index[fin][order][keep], rank[keep]] = p[order][keep]
        out = np.hstack([out_e, out_p.reshape(k, 2 * K)])
        if self.relative:
            ref = np.where(out_e[:, :1] != 0, np.abs(out_e[:, :1]), 1.0) if E else np.ones((k, 1))
            out = np.hstack([out, out / ref])
        return out
