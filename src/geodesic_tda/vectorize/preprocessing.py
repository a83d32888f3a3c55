"""Preprocessing of diagrams: select finite or essential points, scale or clamp coordinates."""

from __future__ import annotations

import numbers

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin, clone
from sklearn.utils.validation import check_is_fitted

from ..diagrams import DiagramSet
from .batch import Stateless, as_flat, call_single, segment_index

__all__ = ["DiagramSelector", "Clamping", "DiagramScaler"]


class DiagramSelector(Stateless, TransformerMixin, BaseEstimator):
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
        pairs, offsets = as_flat(X, "DiagramSelector")
        keep = pairs[:, 1] < self.limit
        if self.point_type == "essential":
            keep = ~keep
        k = offsets.size - 1
        counts = np.bincount(segment_index(offsets)[keep], minlength=k)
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


class Clamping(Stateless, TransformerMixin, BaseEstimator):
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
            pairs, _ = as_flat(X, "DiagramScaler")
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
        pairs, offsets = as_flat(X, "DiagramScaler")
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
        return call_single(self, "scalers_", diag)
