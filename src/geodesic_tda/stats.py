"""Two-sample tests on families of persistence diagrams.

The maximum mean discrepancy (MMD) of Gretton, Borgwardt, Rasch, Schoelkopf and
Smola ("A Kernel Two-Sample Test", JMLR 13, 2012) between two samples
``x_1..x_m`` and ``y_1..y_n`` under a kernel ``k`` is estimated by the
unbiased U-statistic

    MMD^2_u = 1/(m(m-1)) sum_{i != j} k(x_i, x_j) + 1/(n(n-1)) sum_{i != j} k(y_i, y_j)
              - 2/(mn) sum_{i, j} k(x_i, y_j)

or by the biased V-statistic (the same with the diagonal terms and
``1/m^2``, ``1/n^2``). Its null distribution is approximated by relabelling the
pooled sample at random: with ``B`` permutation statistics ``T_b`` and the
observed ``T``, the p-value is ``(1 + #{b : T_b >= T}) / (B + 1)``.

Every permutation statistic is computed at once from the pooled Gram matrix
``K`` and a ``(B, m + n)`` matrix of 0/1 group indicators ``A``:
``a^T K a`` is a row sum of ``(A K) * A``, and the other two block sums follow
from ``a^T K 1`` and ``1^T K 1``. The cost is one matrix product per chunk of
permutations (chunks bound the memory to a few tens of megabytes).

A family of diagrams is a :class:`~geodesic_tda.diagrams.DiagramSet` or a list
of ``(p, 2)`` arrays. :func:`diagram_family` draws one from a mesh (one diagram
per random basepoint), so two shapes can be compared with :func:`compare_meshes`.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ._validation import as_positive_int, as_rng, describe
from .diagrams import DiagramSet

__all__ = [
    "MMDResult",
    "mmd_test",
    "mmd_point_test",
    "sliced_wasserstein_distances",
    "diagram_family",
    "compare_meshes",
    "format_mmd_report",
]

_KERNELS = ("gaussian", "sliced_wasserstein", "precomputed")
# budget, in float64 entries, of one (chunk, m + n) block of the permutation engine
_CHUNK_ENTRIES = 1 << 21


@dataclass(frozen=True, eq=False)
class MMDResult:
    """The outcome of an MMD permutation test.

    Attributes
    ----------
    statistic : float
        The observed MMD^2 estimate (unbiased or biased, see ``unbiased``).
    p_value : float
        ``(1 + #{T_b >= statistic}) / (n_permutations + 1)``.
    null_distribution : ndarray, shape (n_permutations,)
        The permutation statistics ``T_b``.
    n_permutations : int
        ``B``.
    kernel : str
        ``"gaussian"``, ``"sliced_wasserstein"``, ``"precomputed"``, or the
        name of the callable used.
    bandwidth : float or None
        The bandwidth used (after the median heuristic), ``None`` when the
        kernel has none.
    unbiased : bool
        Whether ``statistic`` is the U-statistic (else the V-statistic).
    sizes : tuple of int
        ``(m, n)``, the two sample sizes.
    """

    statistic: float
    p_value: float
    null_distribution: np.ndarray = field(repr=False)
    n_permutations: int
    kernel: str
    bandwidth: float | None
    unbiased: bool = True
    sizes: tuple[int, int] = (0, 0)

    def reject(self, alpha: float = 0.05) -> bool:
        """``True`` when ``p_value <= alpha`` (the samples are declared different)."""
        if not 0.0 < float(alpha) < 1.0:
            raise ValueError(f"alpha must be in (0, 1), got {alpha!r}")
        return bool(self.p_value <= alpha)

    def as_dict(self, null_distribution: bool = False) -> dict:
        """Plain Python values (JSON-ready); the null distribution only if asked."""
        out = {
            "statistic": float(self.statistic),
            "p_value": float(self.p_value),
            "n_permutations": int(self.n_permutations),
            "kernel": self.kernel,
            "bandwidth": None if self.bandwidth is None else float(self.bandwidth),
            "unbiased": bool(self.unbiased),
            "sizes": [int(s) for s in self.sizes],
        }
        if null_distribution:
            out["null_distribution"] = self.null_distribution.tolist()
        return out


# -- inputs ------------------------------------------------------------------------


def _as_family(obj: Any, name: str) -> tuple[str, Any]:
    """Classify ``obj`` as ``("diagrams", list of (p, 2) arrays)`` or
    ``("vectors", (k, d) float64 array)``."""
    if isinstance(obj, DiagramSet):
        return "diagrams", obj.to_list()
    if isinstance(obj, np.ndarray):
        if obj.dtype == object:
            obj = list(obj)
        elif obj.ndim == 2:
            if not (np.issubdtype(obj.dtype, np.number)) or np.issubdtype(obj.dtype, np.complexfloating):
                raise TypeError(f"{name} must hold real numbers, got dtype {obj.dtype}")
            arr = np.asarray(obj, dtype=np.float64)
            if not np.isfinite(arr).all():
                raise ValueError(
                    f"{name} is a 2-D array of vectors and must be finite; it holds "
                    f"{int((~np.isfinite(arr)).sum())} non-finite values (for diagrams with "
                    "essential points pass a list of (p, 2) arrays or a DiagramSet)"
                )
            return "vectors", arr
        else:
            raise ValueError(
                f"{name} must be a DiagramSet, a list of (p, 2) diagrams or a 2-D (k, d) "
                f"array of vectors, got {describe(obj)}"
            )
    if isinstance(obj, (list, tuple)):
        items = list(obj)
        if not items:
            raise ValueError(f"{name} is empty: a sample needs at least one element")
        arrays = [np.asarray(a, dtype=np.float64) for a in items]
        if all(a.ndim == 2 and a.shape[1] == 2 for a in arrays) or all(
            a.size == 0 for a in arrays
        ):
            return "diagrams", [a.reshape(-1, 2) for a in arrays]
        if all(a.ndim == 1 for a in arrays):
            if len({a.size for a in arrays}) != 1:
                raise ValueError(
                    f"{name} is a list of vectors of different lengths "
                    f"{sorted({a.size for a in arrays})[:5]}; they must all have one length"
                )
            return _as_family(np.stack(arrays), name)
        raise ValueError(
            f"{name} must be a list of (p, 2) diagrams or a list of equal-length vectors; "
            f"element shapes are {sorted({a.shape for a in arrays})[:5]}"
        )
    raise TypeError(
        f"{name} must be a DiagramSet, a list of (p, 2) diagrams or a 2-D (k, d) array, "
        f"got {describe(obj)}"
    )


def _finite(diagrams: list[np.ndarray]) -> list[np.ndarray]:
    """Each diagram without its essential (infinite) points and with NaN rejected."""
    out = []
    for i, d in enumerate(diagrams):
        if np.isnan(d).any():
            raise ValueError(f"diagram {i} contains NaN")
        out.append(np.ascontiguousarray(d[np.isfinite(d).all(axis=1)]))
    return out


def _as_bandwidth(bandwidth: Any) -> float | None:
    """``None`` for the median heuristic, else a positive finite float."""
    if isinstance(bandwidth, str):
        if bandwidth != "median":
            raise ValueError(f"bandwidth must be 'median' or a positive number, got {bandwidth!r}")
        return None
    if isinstance(bandwidth, bool) or not isinstance(bandwidth, numbers.Real):
        raise TypeError(f"bandwidth must be 'median' or a positive number, got {describe(bandwidth)}")
    h = float(bandwidth)
    if not (np.isfinite(h) and h > 0):
        raise ValueError(f"bandwidth must be 'median' or a positive finite number, got {h}")
    return h


def _median_heuristic(distances: np.ndarray) -> float:
    """Median of the off-diagonal pairwise distances; if that is 0 (more than half
    of the pairs coincide), the median of the positive ones; 1.0 if all vanish."""
    iu = np.triu_indices(distances.shape[0], k=1)
    d = distances[iu]
    med = float(np.median(d)) if d.size else 0.0
    if med > 0:
        return med
    pos = d[d > 0]
    return float(np.median(pos)) if pos.size else 1.0


def _default_landscape():
    """Persistence landscapes, 5 functions sampled at 100 points (fit on the pooled sample)."""
    from .vectorize import Landscape

    return Landscape(num_landscapes=5, resolution=100)


def _vectorize(vectorizer: Any, pooled: list[np.ndarray]) -> np.ndarray:
    if vectorizer is None:
        vec = _default_landscape()
    else:
        if not (hasattr(vectorizer, "fit") and hasattr(vectorizer, "transform")):
            raise TypeError(
                "vectorizer must have fit and transform methods (e.g. "
                f"geodesic_tda.vectorize.Landscape()), got {type(vectorizer).__name__}"
            )
        try:
            from sklearn.base import clone

            vec = clone(vectorizer)
        except Exception:  # not a scikit-learn estimator: use it as it is
            vec = vectorizer
    V = np.asarray(vec.fit(pooled).transform(pooled), dtype=np.float64)
    if V.ndim != 2 or V.shape[0] != len(pooled):
        raise ValueError(
            f"vectorizer returned shape {V.shape}, expected ({len(pooled)}, d): one row per diagram"
        )
    if not np.isfinite(V).all():
        raise ValueError("vectorizer returned non-finite values")
    return V


def _squared_euclidean(V: np.ndarray) -> np.ndarray:
    sq = np.einsum("ij,ij->i", V, V)
    D2 = sq[:, None] + sq[None, :] - 2.0 * (V @ V.T)
    np.maximum(D2, 0.0, out=D2)
    np.fill_diagonal(D2, 0.0)
    return D2


# -- sliced Wasserstein ------------------------------------------------------------


def sliced_wasserstein_distances(
    X: Any, Y: Any = None, *, num_directions: int = 10
) -> np.ndarray:
    """Pairwise sliced Wasserstein distances between persistence diagrams.

    For a direction ``theta`` the points of ``D1`` together with the diagonal
    projections of the points of ``D2`` are projected on the line of angle
    ``theta``, likewise for ``D2`` with ``D1``'s diagonal projections, and the two
    sorted projections are compared in l1; the distance is the mean over the
    directions (Carriere, Cuturi, Oudot, ICML 2017). The directions are those of
    ``gudhi.representations.SlicedWassersteinDistance(num_directions)``: the
    ``num_directions - 1`` angles ``-pi/2 + j pi / num_directions``,
    ``j = 0 .. num_directions - 2``, so the two give the same values.

    Essential points (infinite death) are dropped first. Diagrams are padded
    with points on the diagonal, which changes nothing (both sorted sequences
    gain the same value), so all pairs of a row are computed at once.

    Parameters
    ----------
    X : DiagramSet or list of (p, 2) arrays
    Y : DiagramSet or list of (p, 2) arrays, optional
        Default: ``X`` (then the result is symmetric with a zero diagonal).
    num_directions : int, default 10
        As in ``gudhi.representations`` (at least 2).

    Returns
    -------
    ndarray, shape (len(X), len(Y))

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.stats import sliced_wasserstein_distances
    >>> D = [np.array([[-2.0, -1.0]]), np.array([[-2.0, -1.0], [-0.5, -0.25]])]
    >>> S = sliced_wasserstein_distances(D)
    >>> S.shape, float(S[0, 0]), bool(S[0, 1] > 0)
    ((2, 2), 0.0, True)
    """
    num_directions = as_positive_int(num_directions, "num_directions")
    if num_directions < 2:
        raise ValueError(
            "num_directions must be >= 2 (gudhi's convention uses num_directions - 1 "
            f"angles), got {num_directions}"
        )
    kind, dx = _as_family(X, "X")
    if kind != "diagrams":
        raise ValueError("X must be persistence diagrams (a DiagramSet or a list of (p, 2) arrays)")
    dx = _finite(dx)
    if Y is None:
        dy, same = dx, True
    else:
        kind, dy = _as_family(Y, "Y")
        if kind != "diagrams":
            raise ValueError("Y must be persistence diagrams (a DiagramSet or a list of (p, 2) arrays)")
        dy, same = _finite(dy), False
    theta = np.linspace(-np.pi / 2, np.pi / 2, num=num_directions, endpoint=False)[:-1]
    lines = np.stack([np.cos(theta), np.sin(theta)])  # (2, M)
    P = max([1] + [d.shape[0] for d in dx] + [d.shape[0] for d in dy])
    px, qx = _projections(dx, lines, P)
    py, qy = (px, qx) if same else _projections(dy, lines, P)
    out = np.zeros((len(dx), len(dy)))
    for i in range(len(dx)):
        start = i + 1 if same else 0
        if start >= len(dy):
            continue
        A = np.concatenate([np.broadcast_to(px[i], py[start:].shape), qy[start:]], axis=1)
        B = np.concatenate([py[start:], np.broadcast_to(qx[i], qy[start:].shape)], axis=1)
        A.sort(axis=1)
        B.sort(axis=1)
        out[i, start:] = np.abs(A - B).sum(axis=1).mean(axis=1)
    if same:
        out = out + out.T
    return out


def _projections(
    diagrams: list[np.ndarray], lines: np.ndarray, P: int
) -> tuple[np.ndarray, np.ndarray]:
    """Projections ``(k, P, M)`` of the points, padded to ``P``, and of their
    diagonal projections."""
    pts = np.zeros((len(diagrams), P, 2))  # padding: the point (0, 0) of the diagonal
    for i, d in enumerate(diagrams):
        pts[i, : d.shape[0]] = d
    proj = pts @ lines
    mid = pts.sum(axis=2, keepdims=True) / 2.0
    diag = mid * lines.sum(axis=0)[None, None, :]
    return proj, diag


# -- the test ----------------------------------------------------------------------


def _gram(
    X: Any, Y: Any, kernel: Any, bandwidth: Any, vectorizer: Any, labels: Any, num_directions: int
) -> tuple[np.ndarray, int, str, float | None, np.ndarray | None]:
    """The pooled Gram matrix (X first), m, the kernel name, the bandwidth, and the
    order that puts a precomputed matrix's first group first (or None)."""
    h = _as_bandwidth(bandwidth)
    if isinstance(kernel, str):
        if kernel not in _KERNELS:
            raise ValueError(
                f"kernel must be one of {', '.join(map(repr, _KERNELS))} or a callable, got {kernel!r}"
            )
    elif not callable(kernel) and not (hasattr(kernel, "fit") and hasattr(kernel, "transform")):
        raise TypeError(
            f"kernel must be a string, a callable k(a, b) or an object with fit/transform, "
            f"got {type(kernel).__name__}"
        )

    if isinstance(kernel, str) and kernel == "precomputed":
        if Y is not None:
            raise ValueError(
                "with kernel='precomputed', pass the pooled Gram matrix as X and the group "
                "of each row as labels=..., and leave Y as None"
            )
        if vectorizer is not None:
            raise ValueError("vectorizer has no effect with kernel='precomputed'; leave it as None")
        if h is not None:
            raise ValueError("bandwidth has no effect with kernel='precomputed'; leave it as 'median'")
        K = np.asarray(X, dtype=np.float64)
        if K.ndim != 2 or K.shape[0] != K.shape[1]:
            raise ValueError(f"a precomputed Gram matrix must be square, got shape {K.shape}")
        if not np.isfinite(K).all():
            raise ValueError("the precomputed Gram matrix must be finite")
        if not np.allclose(K, K.T, rtol=1e-10, atol=1e-12):
            raise ValueError("the precomputed Gram matrix must be symmetric")
        if labels is None:
            raise ValueError("kernel='precomputed' needs labels=: the group (two values) of each row")
        lab = np.asarray(labels)
        if lab.ndim != 1 or lab.shape[0] != K.shape[0]:
            raise ValueError(
                f"labels must be 1-D with one entry per row of the Gram matrix ({K.shape[0]}), "
                f"got shape {lab.shape}"
            )
        groups = np.unique(lab)
        if groups.size != 2:
            raise ValueError(f"labels must take exactly two values, got {groups.size}: {groups[:5].tolist()}")
        first = lab == groups[0]
        order = np.concatenate([np.flatnonzero(first), np.flatnonzero(~first)])
        K = K[np.ix_(order, order)]
        return K, int(first.sum()), "precomputed", None, order
    if labels is not None:
        raise ValueError("labels are only used with kernel='precomputed'; pass X and Y instead")
    if Y is None:
        raise ValueError("Y is missing: give two samples X and Y (or kernel='precomputed' and labels)")

    kx, ax = _as_family(X, "X")
    ky, ay = _as_family(Y, "Y")
    if kx != ky:
        raise ValueError(f"X and Y must be of one kind, got X as {kx} and Y as {ky}")
    m = len(ax)
    if kx == "vectors" and ax.shape[1] != ay.shape[1]:
        raise ValueError(f"X and Y vectors must have the same length, got {ax.shape[1]} and {ay.shape[1]}")

    if isinstance(kernel, str) and kernel == "gaussian":
        if kx == "diagrams":
            V = _vectorize(vectorizer, _finite(ax) + _finite(ay))
        else:
            if vectorizer is not None:
                raise ValueError(
                    "vectorizer applies to diagrams, but X and Y are already vectors; leave it as None"
                )
            V = np.concatenate([ax, ay])
        D2 = _squared_euclidean(V)
        if h is None:
            h = _median_heuristic(np.sqrt(D2))
        return np.exp(-D2 / (2.0 * h * h)), m, "gaussian", h, None

    if isinstance(kernel, str) and kernel == "sliced_wasserstein":
        if kx != "diagrams":
            raise ValueError("kernel='sliced_wasserstein' compares diagrams, but X and Y are vectors")
        if vectorizer is not None:
            raise ValueError("vectorizer has no effect with kernel='sliced_wasserstein'; leave it as None")
        S = sliced_wasserstein_distances(ax + ay, num_directions=num_directions)
        if h is None:
            h = _median_heuristic(S)
        return np.exp(-S / h), m, "sliced_wasserstein", h, None

    # a user kernel: an object with fit/transform (gudhi.representations kernels) or k(a, b)
    if h is not None:
        raise ValueError("bandwidth has no effect with a user kernel; set it inside the kernel")
    if kx == "diagrams":
        items = _finite(ax) + _finite(ay)
        if vectorizer is not None:
            V = _vectorize(vectorizer, items)
            items = list(V)
    else:
        if vectorizer is not None:
            raise ValueError(
                "vectorizer applies to diagrams, but X and Y are already vectors; leave it as None"
            )
        items = list(np.concatenate([ax, ay]))
    N = len(items)
    if hasattr(kernel, "fit") and hasattr(kernel, "transform"):
        K = np.asarray(kernel.fit(items).transform(items), dtype=np.float64)
        name = type(kernel).__name__
    else:
        K = np.empty((N, N))
        for i in range(N):
            for j in range(i, N):
                K[i, j] = K[j, i] = float(kernel(items[i], items[j]))
        name = getattr(kernel, "__name__", type(kernel).__name__)
    if K.shape != (N, N) or not np.isfinite(K).all():
        raise ValueError(f"the kernel must give a finite ({N}, {N}) Gram matrix, got shape {K.shape}")
    return 0.5 * (K + K.T), m, name, None, None


def _mmd_from_indicators(
    K: np.ndarray, A: np.ndarray, m: int, unbiased: bool, rowsum: np.ndarray, total: float
) -> np.ndarray:
    """MMD^2 for each row ``a`` of the 0/1 matrix ``A`` (``a_i = 1``: element i in X)."""
    n = K.shape[0] - m
    KA = A @ K
    xx = np.einsum("ij,ij->i", KA, A)  # a^T K a
    x1 = A @ rowsum  # a^T K 1
    xy = x1 - xx  # a^T K b
    yy = total - 2.0 * x1 + xx  # b^T K b
    if unbiased:
        d = np.diag(K)
        dx = A @ d
        dy = d.sum() - dx
        return (xx - dx) / (m * (m - 1)) + (yy - dy) / (n * (n - 1)) - 2.0 * xy / (m * n)
    return xx / (m * m) + yy / (n * n) - 2.0 * xy / (m * n)


def _permutation_test(
    K: np.ndarray, m: int, n_permutations: int, unbiased: bool, rng: np.random.Generator
) -> tuple[float, np.ndarray, float]:
    N = K.shape[0]
    rowsum = K.sum(axis=1)
    total = float(rowsum.sum())
    base = np.zeros(N)
    base[:m] = 1.0
    T = float(_mmd_from_indicators(K, base[None, :], m, unbiased, rowsum, total)[0])
    chunk = max(1, _CHUNK_ENTRIES // N)
    null = np.empty(n_permutations)
    for start in range(0, n_permutations, chunk):
        stop = min(n_permutations, start + chunk)
        A = rng.permuted(np.broadcast_to(base, (stop - start, N)), axis=1)
        null[start:stop] = _mmd_from_indicators(K, A, m, unbiased, rowsum, total)
    # ties within rounding count as >= (conservative): the identity relabelling gives T itself
    tol = 1e-12 * max(1.0, float(np.abs(K).max()))
    p = (1.0 + np.count_nonzero(null >= T - tol)) / (n_permutations + 1.0)
    return T, null, p


def mmd_test(
    X: Any,
    Y: Any = None,
    *,
    kernel: str | Callable | Any = "gaussian",
    bandwidth: float | str = "median",
    vectorizer: Any = None,
    n_permutations: int = 1000,
    unbiased: bool = True,
    random_state: Any = None,
    labels: Any = None,
    num_directions: int = 10,
) -> MMDResult:
    """Kernel two-sample test (MMD) with a permutation null.

    Parameters
    ----------
    X, Y : DiagramSet, list of (p, 2) arrays, or (k, d) arrays
        The two samples: families of persistence diagrams, or vectors (for
        example diagrams already vectorized). Diagrams lose their essential
        points (infinite death) before they are vectorized or compared with the
        sliced Wasserstein kernel; use the engine's ``essential="finite"`` to
        keep that class as a finite point. With ``kernel="precomputed"``, ``X``
        is the pooled ``(N, N)`` Gram matrix and ``Y`` stays ``None``.
    kernel : {"gaussian", "sliced_wasserstein", "precomputed"}, callable or object
        - ``"gaussian"``: ``exp(-||u - v||^2 / (2 bandwidth^2))`` on vectors;
          diagrams are vectorized first with ``vectorizer``.
        - ``"sliced_wasserstein"``: ``exp(-SW(D, E) / bandwidth)`` on diagrams
          (the convention of ``gudhi.representations.SlicedWassersteinKernel``;
          see :func:`sliced_wasserstein_distances`; ``num_directions`` applies).
        - ``"precomputed"``: ``X`` is the Gram matrix, ``labels`` the group of
          each row (two distinct values; the smaller one is the first sample).
        - a callable ``k(a, b) -> float`` on two elements (vectors, or finite
          diagrams, or vectorized diagrams if ``vectorizer`` is given), called
          once per pair: slow beyond a few hundred elements;
        - an object with ``fit``/``transform`` returning a Gram matrix, such as
          ``gudhi.representations.SlicedWassersteinKernel()``.
    bandwidth : "median" or float, default "median"
        For the two named kernels. ``"median"`` is the median heuristic: the
        median pairwise distance (Euclidean for ``"gaussian"``, sliced
        Wasserstein for ``"sliced_wasserstein"``) over the pooled sample; if
        that median is 0, the median of the positive distances.
    vectorizer : object with fit/transform, optional
        Turns a list of finite diagrams into a ``(k, d)`` array; it is cloned and
        fitted on the pooled sample, so both samples share one grid. Default:
        persistence landscapes, ``Landscape(num_landscapes=5, resolution=100)``.
    n_permutations : int, default 1000
        ``B``, the number of random relabellings.
    unbiased : bool, default True
        The U-statistic ``MMD^2_u`` (it can be negative) or, if ``False``, the
        biased V-statistic ``MMD^2_b``.
    random_state : None, int or numpy Generator
        Seeds the permutations.
    labels : array_like, optional
        Only with ``kernel="precomputed"``.
    num_directions : int, default 10
        Only with ``kernel="sliced_wasserstein"``.

    Returns
    -------
    MMDResult

    Notes
    -----
    The p-value is ``(1 + #{b : T_b >= T}) / (B + 1)`` (a valid p-value:
    never below ``1 / (B + 1)``); statistics within ``1e-12 max|K|`` of ``T``
    count as ties. All ``B`` statistics come from matrix products on the pooled
    Gram matrix (no loop over permutations). The test assumes the elements of
    each sample are independent draws; see :func:`mmd_point_test` for the
    point-level variant.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.stats import mmd_test
    >>> rng = np.random.default_rng(0)
    >>> same = mmd_test(rng.normal(size=(40, 3)), rng.normal(size=(40, 3)), random_state=0)
    >>> moved = mmd_test(rng.normal(size=(40, 3)), rng.normal(1.0, size=(40, 3)), random_state=0)
    >>> bool(same.p_value > 0.05), bool(moved.p_value < 0.01)
    (True, True)
    """
    B = as_positive_int(n_permutations, "n_permutations")
    if not isinstance(unbiased, (bool, np.bool_)):
        raise TypeError(f"unbiased must be True or False, got {describe(unbiased)}")
    rng = as_rng(random_state)
    K, m, name, h, _ = _gram(X, Y, kernel, bandwidth, vectorizer, labels, num_directions)
    n = K.shape[0] - m
    need = 2 if unbiased else 1
    if m < need or n < need:
        raise ValueError(
            f"each sample needs at least {need} elements for the "
            f"{'unbiased' if unbiased else 'biased'} statistic, got sizes {m} and {n}"
        )
    T, null, p = _permutation_test(K, m, B, bool(unbiased), rng)
    return MMDResult(
        statistic=T,
        p_value=float(p),
        null_distribution=null,
        n_permutations=B,
        kernel=name,
        bandwidth=h,
        unbiased=bool(unbiased),
        sizes=(m, n),
    )


def mmd_point_test(
    diagram_x: Any,
    diagram_y: Any,
    *,
    bandwidth: float | str = "median",
    n_permutations: int = 1000,
    unbiased: bool = True,
    random_state: Any = None,
) -> MMDResult:
    """The point-level variant of the 2015 reproduction: pool the points of two
    single diagrams and permute them.

    Each diagram's finite points are taken as a sample in the plane and the
    Gaussian-kernel MMD test of :func:`mmd_test` is run on the two point
    clouds. It is offered to reproduce that experiment; note that the points of
    one diagram are not independent draws, so the permutation p-value has no
    guarantee here. Prefer :func:`mmd_test` on families of diagrams.

    Parameters
    ----------
    diagram_x, diagram_y : (p, 2) array_like
        Two persistence diagrams; essential points are dropped. Each needs at
        least two finite points.
    bandwidth, n_permutations, unbiased, random_state
        As in :func:`mmd_test`.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.stats import mmd_point_test
    >>> a = np.array([[-3.0, np.inf], [-2.0, -1.0], [-1.5, -1.2], [-1.1, -0.9]])
    >>> r = mmd_point_test(a, a, n_permutations=99, random_state=0)
    >>> r.sizes, bool(r.p_value > 0.5)
    ((3, 3), True)
    """
    pts = []
    for name, d in (("diagram_x", diagram_x), ("diagram_y", diagram_y)):
        a = np.asarray(d, dtype=np.float64)
        if a.size == 0:
            a = a.reshape(0, 2)
        if a.ndim != 2 or a.shape[1] != 2:
            raise ValueError(f"{name} must be a (p, 2) diagram, got shape {a.shape}")
        pts.append(_finite([a])[0])
    return mmd_test(
        pts[0],
        pts[1],
        kernel="gaussian",
        bandwidth=bandwidth,
        n_permutations=n_permutations,
        unbiased=unbiased,
        random_state=random_state,
    )


# -- families of diagrams from meshes ----------------------------------------------------


def diagram_family(
    mesh: Any,
    n_basepoints: int = 100,
    *,
    seed: Any = None,
    sampling: str = "area",
    normalize: bool = False,
    graph: Any = None,
    **diagram_options: Any,
) -> DiagramSet:
    """A random family of basepoint diagrams of one mesh.

    Parameters
    ----------
    mesh : Mesh, trimesh.Trimesh, (vertices, faces) or path
    n_basepoints : int, default 100
        Distinct basepoints drawn without replacement (at most the number of
        vertices).
    seed : None, int or numpy Generator
    sampling : {"area", "uniform"}, default "area"
        ``"area"`` draws vertices with probability proportional to their area
        (a third of the incident faces' areas), so the family does not depend
        on how densely each part is meshed; ``"uniform"`` draws every vertex
        with the same probability.
    normalize : bool, default False
        Divide the diagrams by ``sqrt(mesh.area())``, so shapes of different
        sizes compare (geodesic distances scale with the shape).
    graph : MeshGraph, optional
        A graph already built for ``mesh`` (saves building it again).
    **diagram_options
        Passed to :meth:`geodesic_tda.persistence.MeshGraph.diagrams`
        (``essential``, ``min_persistence``, ``n_threads``).

    Returns
    -------
    DiagramSet
        One diagram per basepoint; ``metadata`` records the options.

    Examples
    --------
    >>> import numpy as np, trimesh
    >>> from geodesic_tda.stats import diagram_family
    >>> sphere = trimesh.creation.icosphere(subdivisions=2)
    >>> fam = diagram_family(sphere, 10, seed=0, normalize=True)
    >>> len(fam), fam.metadata["normalize"]
    (10, True)
    """
    from ._validation import as_choice
    from .mesh import as_mesh
    from .persistence import MeshGraph

    mesh = as_mesh(mesh)
    k = as_positive_int(n_basepoints, "n_basepoints")
    as_choice(sampling, ("area", "uniform"), "sampling")
    if not isinstance(normalize, (bool, np.bool_)):
        raise TypeError(f"normalize must be True or False, got {describe(normalize)}")
    nv = mesh.n_vertices
    if k > nv:
        raise ValueError(f"n_basepoints must be at most the number of vertices ({nv}), got {k}")
    rng = as_rng(seed, "seed")
    if sampling == "area":
        w = mesh.vertex_areas()  # finite: a Mesh's coordinates are at most 1e40 in magnitude
        if np.count_nonzero(w) < k:  # isolated or degenerate vertices: fall back to uniform
            w = np.ones(nv)
        basepoints = rng.choice(nv, size=k, replace=False, p=w / w.sum())
    else:
        basepoints = rng.choice(nv, size=k, replace=False)
    basepoints = np.sort(basepoints).astype(np.int64)
    if graph is None:
        graph = MeshGraph(mesh)
    ds = graph.diagrams(basepoints, **diagram_options)
    meta = dict(ds.metadata)
    meta.update(n_basepoints=k, sampling=sampling, normalize=bool(normalize))
    if normalize:
        scale = float(np.sqrt(mesh.area()))
        if not scale > 0:
            raise ValueError("cannot normalize: the mesh has zero surface area")
        meta["scale"] = scale
        return DiagramSet(ds.pairs / scale, ds.offsets, ds.basepoints, meta)
    return DiagramSet(ds.pairs, ds.offsets, ds.basepoints, meta)


def compare_meshes(
    mesh_a: Any,
    mesh_b: Any,
    *,
    n_basepoints: int = 100,
    n_permutations: int = 1000,
    seed: Any = None,
    normalize: bool = True,
    sampling: str = "area",
    kernel: Any = "gaussian",
    bandwidth: float | str = "median",
    vectorizer: Any = None,
    unbiased: bool = True,
    essential: str = "finite",
) -> MMDResult:
    """MMD test between the diagram families of two meshes.

    Draws :func:`diagram_family` of ``n_basepoints`` on each mesh (scaled by
    ``1 / sqrt(area)`` when ``normalize``), then runs :func:`mmd_test`. The
    default ``essential="finite"`` keeps the basepoint's class as a finite
    point (its birth is minus the eccentricity of the basepoint) so the
    vectorization sees it.

    Examples
    --------
    >>> import trimesh
    >>> from geodesic_tda.stats import compare_meshes
    >>> a = trimesh.creation.icosphere(subdivisions=2)
    >>> r = compare_meshes(a, a, n_basepoints=20, n_permutations=99, seed=0)
    >>> r.sizes
    (20, 20)
    """
    rng = as_rng(seed, "seed")
    fams = [
        diagram_family(
            m, n_basepoints, seed=rng, sampling=sampling, normalize=normalize, essential=essential
        )
        for m in (mesh_a, mesh_b)
    ]
    return mmd_test(
        fams[0],
        fams[1],
        kernel=kernel,
        bandwidth=bandwidth,
        vectorizer=vectorizer,
        n_permutations=n_permutations,
        unbiased=unbiased,
        random_state=rng,
    )


def format_mmd_report(
    result: MMDResult, *, names: tuple[str, str] = ("A", "B"), alpha: float = 0.05
) -> str:
    """A few lines of text describing an :class:`MMDResult` and its decision.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.stats import MMDResult, format_mmd_report
    >>> r = MMDResult(0.1, 0.001, np.zeros(999), 999, "gaussian", 0.5, True, (100, 100))
    >>> print(format_mmd_report(r, names=("human", "ant")))
    MMD two-sample test: human (100 diagrams) vs ant (100 diagrams)
      kernel gaussian, bandwidth 0.5, unbiased MMD^2 = 0.1
      p-value 0.001 with 999 permutations
      decision at alpha = 0.05: different
    """
    bw = "none" if result.bandwidth is None else f"{result.bandwidth:.4g}"
    est = "unbiased" if result.unbiased else "biased"
    verdict = "different" if result.reject(alpha) else "same (not rejected)"
    return (
        f"MMD two-sample test: {names[0]} ({result.sizes[0]} diagrams) vs "
        f"{names[1]} ({result.sizes[1]} diagrams)\n"
        f"  kernel {result.kernel}, bandwidth {bw}, {est} MMD^2 = {result.statistic:.6g}\n"
        f"  p-value {result.p_value:.4g} with {result.n_permutations} permutations\n"
        f"  decision at alpha = {alpha:g}: {verdict}"
    )
