"""The batch machinery the vectorizers share: flat pairs, grids, padding and chunks.

A set of diagrams travels as flat ``(N, 2)`` pairs and ``(k + 1,)`` offsets
(:func:`as_flat`); per-diagram work pads the diagrams of a chunk to a common width
(:func:`padded_index`, :func:`gather`, :func:`pad`; chunks of about
:data:`CHUNK_ELEMENTS` values from :func:`size_chunks`), and grid work drops values at
grid indices (:func:`grid_index`) and sums them along the grid (:func:`cumsum_rows`).
:func:`fit_grid` learns the sample grids the way ``gudhi.representations`` does; the
C++ kernels of ``geodesic_tda._core`` are :data:`KERNELS`, run on :func:`n_threads`.
"""

from __future__ import annotations

import numbers
import os
from typing import Any

import numpy as np
from sklearn.base import clone

from ..diagrams import DiagramSet

try:  # the compiled ground floor; numpy kernels stand in for a source tree
    from .. import _core
except ImportError:  # pragma: no cover - depends on the build
    _core = None

__all__ = [
    "CHUNK_ELEMENTS",
    "KERNELS",
    "cpp_kernels",
    "n_threads",
    "constant_weight",
    "as_flat",
    "reject_infinite",
    "check_int",
    "check_range",
    "segment_index",
    "padded_index",
    "gather",
    "pad",
    "grid_index",
    "cumsum_rows",
    "size_chunks",
    "point_weights",
    "fit_grid",
    "sorted_grid",
    "call_single",
    "Stateless",
]

#: Working arrays of the batch kernels hold about this many float64 values.
CHUNK_ELEMENTS = 1 << 16
#: The C++ kernels (``landscapes``, ``silhouettes``, ``persistence_images`` of
#: ``geodesic_tda._core``), or None: the numpy kernels. Read at every ``transform``
#: (:func:`cpp_kernels`), so setting it to None runs the numpy ones (the tests and
#: ``benchmarks/bench_vectorize.py`` compare both).
KERNELS = _core if hasattr(_core, "landscapes") else None
# below this many diagrams the C++ kernels run on one thread
_MIN_DIAGRAMS_PER_THREAD = 256


def cpp_kernels():
    """The C++ kernels in use now (:data:`KERNELS`), or None for the numpy ones."""
    return KERNELS


def n_threads(n_diagrams: int) -> int:
    """Threads for a C++ batch of ``n_diagrams`` (the output does not depend on it)."""
    return int(max(1, min(os.cpu_count() or 1, n_diagrams // _MIN_DIAGRAMS_PER_THREAD)))


def constant_weight(x):
    """The default weight of :class:`Silhouette` and :class:`PersistenceImage`: 1 for every point."""
    return 1.0


# ---------------------------------------------------------------------------------------------
# input handling
# ---------------------------------------------------------------------------------------------
def as_flat(X: Any, who: str) -> tuple[np.ndarray, np.ndarray]:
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


def reject_infinite(pairs: np.ndarray, who: str) -> None:
    """ValueError, saying how to drop or clamp them, when ``pairs`` has infinite deaths."""
    n_inf = int(np.count_nonzero(pairs[:, 1] == np.inf)) if pairs.size else 0
    if n_inf:
        raise ValueError(
            f"{who}: X has {n_inf} points with infinite death; {who} of such points are "
            "undefined (gudhi.representations returns nan). Drop them with "
            "DiagramSelector(use=True) (or DiagramSet.finite()), clamp them with "
            "DiagramScaler(use=True, scalers=[([1], Clamping(maximum=0.0))]), or compute the "
            "diagrams with essential='drop' or 'finite'"
        )


def check_int(value: Any, name: str, who: str, minimum: int = 1) -> int:
    """``value`` as an int >= ``minimum`` (TypeError or ValueError naming ``who`` and ``name``)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{who}: {name} must be an int >= {minimum}, got {value!r}")
    if value < minimum:
        raise ValueError(f"{who}: {name} must be an int >= {minimum}, got {value}")
    return int(value)


def check_range(value: Any, length: int, name: str, who: str) -> np.ndarray:
    """``value`` as a float64 array of ``length`` numbers, ``nan`` for an end to learn."""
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


def segment_index(offsets: np.ndarray) -> np.ndarray:
    """The diagram of each flat pair: ``(offsets[-1],)`` int64 indices into the diagrams."""
    return np.repeat(np.arange(offsets.size - 1, dtype=np.int64), np.diff(offsets))


def padded_index(offsets: np.ndarray, rows: np.ndarray, width: int):
    """Flat pair index of the first ``width`` points of diagrams ``rows`` and the mask of the
    real ones: ``(len(rows), width)`` arrays (padding slots point at pair 0)."""
    sizes = offsets[rows + 1] - offsets[rows]
    cols = np.arange(width)
    mask = cols < sizes[:, None]
    idx = np.where(mask, offsets[rows][:, None] + cols, 0)
    return idx, mask


def gather(values: np.ndarray, idx: np.ndarray, mask: np.ndarray, fill: float) -> np.ndarray:
    """``values[idx]`` where ``mask``, ``fill`` elsewhere (from :func:`padded_index`)."""
    if values.size == 0:
        return np.full(idx.shape, fill)
    out = values.take(idx)
    out[~mask] = fill
    return out


def pad(values: np.ndarray, offsets: np.ndarray, rows: np.ndarray, width: int, fill: float):
    """``(len(rows), width)`` array of the per-point values of diagrams ``rows``, padded."""
    idx, mask = padded_index(offsets, rows, width)
    return gather(values, idx, mask, fill)


def grid_index(grid: np.ndarray, v: np.ndarray, side: str) -> np.ndarray:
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


def cumsum_rows(acc: np.ndarray) -> np.ndarray:
    """In-place cumulative sum down the rows of a C-contiguous ``(R, k)`` array (one vector add
    per row: numpy's ``cumsum(axis=0)`` walks each column with a large stride)."""
    for i in range(1, acc.shape[0]):
        np.add(acc[i], acc[i - 1], out=acc[i])
    return acc


def size_chunks(sizes: np.ndarray, cost, minimum_width: int = 1, budget: int = CHUNK_ELEMENTS):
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


def point_weights(weight, points: np.ndarray) -> np.ndarray:
    """``weight(p)`` of every point (ones for :func:`constant_weight`, without calling it)."""
    if weight is constant_weight:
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


def fit_grid(est, pairs: np.ndarray, who: str) -> None:
    """Set ``est.sample_range_`` and ``est.grid_`` from its ``resolution``, ``sample_range``
    (``nan`` ends learned from ``pairs``) and ``keep_endpoints``, as GUDHI does."""
    resolution = check_int(est.resolution, "resolution", who)
    sample_range = check_range(est.sample_range, 2, "sample_range", who)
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


def sorted_grid(grid: np.ndarray):
    """The grid in increasing order and the permutation back (None when already sorted)."""
    if grid.size < 2 or np.all(grid[1:] >= grid[:-1]):
        return grid, None
    order = np.argsort(grid, kind="stable")
    return grid[order], np.argsort(order)


def call_single(est, attr: str, diag):
    """``est`` on one diagram: transformed if fitted (has ``attr``), else a clone fitted on it."""
    if hasattr(est, attr):
        return est.transform([diag])[0]
    return clone(est).fit_transform([diag])[0]


class Stateless:
    """For transformers that learn nothing: tells scikit-learn they need no fit, so a
    pipeline ending in one counts as fitted (``check_is_fitted`` looks for learned
    ``*_`` attributes otherwise)."""

    def __sklearn_tags__(self):  # scikit-learn >= 1.6
        tags = super().__sklearn_tags__()
        tags.requires_fit = False
        return tags

    def _more_tags(self):  # earlier versions
        return {"requires_fit": False, "stateless": True}
