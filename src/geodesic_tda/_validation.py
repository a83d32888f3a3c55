"""Input validation shared by every public entry point.

Each check is done once, here, in Python, with a message that names the
argument, what was received and what was expected. The C++ core re-checks
bounds and raises ``IndexError`` / ``ValueError`` as a second line of defence.
"""

from __future__ import annotations

import numbers
import operator
from typing import Any

import numpy as np

__all__ = [
    "describe",
    "as_rng",
    "as_proba",
    "as_class_labels",
    "as_int_labels",
    "as_vertices",
    "COORDINATE_MAX",
    "EXTENT_MIN",
    "as_faces",
    "as_basepoints",
    "as_n_threads",
    "as_choice",
    "as_nonnegative_float",
    "as_positive_int",
]


def gz_hint(path: Any) -> str:
    """For a missing file: ``" ('<path>.gz' exists: pass that name)"`` when that gzipped
    file exists, else ``""`` (the Labeled PSB sample is gzipped)."""
    from pathlib import Path

    p = Path(path)
    gz = p.with_name(p.name + ".gz")
    return f" ({str(gz)!r} exists: pass that name)" if gz.is_file() else ""


def describe(x: Any) -> str:
    """A short description of a received value, for error messages."""
    if isinstance(x, np.ndarray):
        return f"an array of shape {x.shape} and dtype {x.dtype}"
    return f"{type(x).__name__} {x!r}"[:200]


_describe = describe


def as_rng(random_state: Any, name: str = "random_state") -> np.random.Generator:
    """A numpy ``Generator`` from a seed: ``None`` (fresh entropy), an int >= 0, a
    ``SeedSequence``, a ``Generator`` (returned as it is, so draws advance it) or a legacy
    ``RandomState`` (which seeds a new Generator from one draw, ``randint(2**31)``)."""
    if isinstance(random_state, np.random.Generator):
        return random_state
    if isinstance(random_state, np.random.RandomState):
        return np.random.default_rng(random_state.randint(2**31))
    if isinstance(random_state, np.random.SeedSequence) or random_state is None:
        return np.random.default_rng(random_state)
    if isinstance(random_state, numbers.Integral) and not isinstance(random_state, (bool, np.bool_)):
        if random_state < 0:
            raise ValueError(f"{name} must be an int >= 0, a numpy Generator or None, got {random_state}")
        return np.random.default_rng(int(random_state))
    raise TypeError(f"{name} must be None, an int >= 0 or a numpy Generator, got {describe(random_state)}")


# The valid range of vertex coordinates: |x| <= COORDINATE_MAX, and vertices that do not
# all coincide span at least EXTENT_MIN (the largest side of their bounding box). Within
# it, a product of up to seven lengths (squared lengths, areas, cotangents, path sums over
# 2^31 edges) stays a normal float64, far from overflow (1.8e308) and underflow (2.2e-308).
# The C++ core checks the same bounds (build_mesh_graph in cpp/src/graph.cpp).
COORDINATE_MAX = 1e40
EXTENT_MIN = 1e-40


def as_vertices(vertices: Any, name: str = "vertices") -> np.ndarray:
    """Return ``vertices`` as a C-contiguous float64 ``(n, 3)`` array of finite values
    in the valid range: every ``|coordinate| <= 1e40`` (``COORDINATE_MAX``), and the
    largest side of their bounding box either 0 (all vertices coincide) or ``>= 1e-40``
    (``EXTENT_MIN``)."""
    if isinstance(vertices, (str, bytes)) or vertices is None:
        raise TypeError(f"{name} must be an (n, 3) array of floats, got {_describe(vertices)}")
    try:
        arr = np.asarray(vertices)
    except Exception as exc:  # ragged lists and the like
        raise TypeError(f"{name} must be an (n, 3) array of floats: {exc}") from None
    if arr.dtype == object or not (
        np.issubdtype(arr.dtype, np.floating)
        or np.issubdtype(arr.dtype, np.integer)
        or arr.dtype == np.bool_
    ):
        raise TypeError(f"{name} must be an (n, 3) array of floats, got {_describe(arr)}")
    if arr.dtype == np.bool_:
        raise TypeError(f"{name} must be an (n, 3) array of floats, got booleans")
    if arr.ndim != 2 or arr.shape[1] != 3:
        hint = " (did you mean to transpose?)" if arr.ndim == 2 and arr.shape[0] == 3 else ""
        raise ValueError(f"{name} must have shape (n, 3), got shape {arr.shape}{hint}")
    if arr.shape[0] == 0:
        raise ValueError(f"{name} is empty: a mesh needs at least one vertex")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    finite = np.isfinite(arr)
    if not finite.all():
        row = int(np.argwhere(~finite)[0, 0])
        raise ValueError(
            f"{name} must be finite, but vertex {row} is {arr[row].tolist()} "
            f"({int((~finite.all(axis=1)).sum())} non-finite vertices in all)"
        )
    big = np.abs(arr) > COORDINATE_MAX
    if big.any():
        row = int(np.argwhere(big)[0, 0])
        raise ValueError(
            f"{name} must have coordinates of magnitude at most {COORDINATE_MAX:g}, but vertex "
            f"{row} is {arr[row].tolist()} ({int(big.any(axis=1).sum())} such vertices in all): "
            "rescale the mesh (distances and diagrams scale with it; a power of two keeps them exact)"
        )
    extent = float((arr.max(axis=0) - arr.min(axis=0)).max())
    if 0.0 < extent < EXTENT_MIN:
        raise ValueError(
            f"{name} span only {extent:.3g} (the largest side of their bounding box), below the "
            f"smallest supported extent {EXTENT_MIN:g}, where squared lengths and areas underflow: "
            f"rescale the mesh, e.g. multiply it by 2.0**{-int(np.floor(np.log2(extent)))} "
            "(distances and diagrams scale with it, exactly for a power of two)"
        )
    return arr


def as_faces(faces: Any, n_vertices: int, name: str = "faces") -> np.ndarray:
    """Return ``faces`` as a C-contiguous int64 ``(m, 3)`` array of valid vertex indices."""
    if isinstance(faces, (str, bytes)) or faces is None:
        raise TypeError(f"{name} must be an (m, 3) array of integers, got {_describe(faces)}")
    try:
        arr = np.asarray(faces)
    except Exception as exc:
        raise TypeError(f"{name} must be an (m, 3) array of integers: {exc}") from None
    if arr.size == 0 and arr.dtype == np.float64:
        arr = arr.astype(np.int64)  # an empty list arrives as float64
    if np.issubdtype(arr.dtype, np.floating):
        if not np.isfinite(arr).all() or not np.array_equal(arr, np.round(arr)):
            raise TypeError(
                f"{name} must hold integer vertex indices, got non-integer values "
                f"(dtype {arr.dtype})"
            )
        arr = arr.astype(np.int64)
    if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(f"{name} must be an (m, 3) array of integers, got {_describe(arr)}")
    if arr.ndim != 2 or arr.shape[1] != 3:
        hint = " (did you mean to transpose?)" if arr.ndim == 2 and arr.shape[0] == 3 else ""
        raise ValueError(
            f"{name} must have shape (m, 3) (triangles), got shape {arr.shape}{hint}"
        )
    if arr.shape[0] == 0:
        raise ValueError(f"{name} is empty: a mesh needs at least one triangle")
    if np.issubdtype(arr.dtype, np.unsignedinteger) and arr.max() > np.iinfo(np.int64).max:
        raise ValueError(f"{name} holds indices too large for int64")
    arr = np.ascontiguousarray(arr, dtype=np.int64)
    lo, hi = int(arr.min()), int(arr.max())
    if lo < 0:
        face = int(np.argwhere(arr < 0)[0, 0])
        raise ValueError(
            f"{name} must hold vertex indices >= 0, but face {face} is {arr[face].tolist()}"
        )
    if hi >= n_vertices:
        raise ValueError(
            f"{name} refer to vertex {hi} but the mesh has {n_vertices} vertices "
            f"(valid indices are 0..{n_vertices - 1}; are the faces 1-based?)"
        )
    return arr


def as_basepoints(basepoints: Any, n_vertices: int, name: str = "basepoints") -> np.ndarray:
    """Return ``basepoints`` as a 1-D int64 array of indices in ``[0, n_vertices)``.

    ``None`` means every vertex. A single integer is accepted as one basepoint.
    """
    if basepoints is None:
        return np.arange(n_vertices, dtype=np.int64)
    if isinstance(basepoints, (str, bytes)):
        raise TypeError(f"{name} must be integers, got {_describe(basepoints)}")
    if isinstance(basepoints, numbers.Integral) and not isinstance(basepoints, bool):
        basepoints = [int(basepoints)]
    try:
        arr = np.asarray(basepoints)
    except Exception as exc:
        raise TypeError(f"{name} must be a 1-D sequence of vertex indices: {exc}") from None
    if arr.dtype == np.bool_:
        raise TypeError(
            f"{name} must be vertex indices, got a boolean array "
            "(use np.flatnonzero(mask) to turn a mask into indices)"
        )
    if arr.size == 0:
        raise ValueError(f"{name} is empty: give at least one vertex index, or None for all")
    if np.issubdtype(arr.dtype, np.floating):
        if not np.isfinite(arr).all() or not np.array_equal(arr, np.round(arr)):
            raise TypeError(f"{name} must be integer vertex indices, got {_describe(arr)}")
        arr = arr.astype(np.int64)
    if not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(f"{name} must be integer vertex indices, got {_describe(arr)}")
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {arr.shape}")
    arr = np.ascontiguousarray(arr, dtype=np.int64)
    bad = (arr < 0) | (arr >= n_vertices)
    if bad.any():
        first = int(arr[np.argmax(bad)])
        raise IndexError(
            f"{name} must be in 0..{n_vertices - 1} (the mesh has {n_vertices} vertices), "
            f"got {first}"
        )
    return arr


def as_scale(scale: Any) -> float | None:
    """A length to measure radii in: ``None`` (the caller's default) or a finite number > 0."""
    if scale is None:
        return None
    if isinstance(scale, bool) or not isinstance(scale, numbers.Real) or not (np.isfinite(scale) and scale > 0):
        raise ValueError(f"scale must be a finite number > 0, got {scale!r}")
    return float(scale)


def as_n_threads(n_threads: Any, name: str = "n_threads") -> int:
    """Return a thread count: ``None`` or ``-1`` means every core, else an int >= 1."""
    import os

    if n_threads is None:
        return max(1, os.cpu_count() or 1)
    if isinstance(n_threads, bool) or not isinstance(n_threads, numbers.Integral):
        raise TypeError(f"{name} must be an int >= 1, or -1/None for all cores, got {_describe(n_threads)}")
    n = operator.index(n_threads)
    if n == -1:
        return max(1, os.cpu_count() or 1)
    if n < 1:
        raise ValueError(f"{name} must be >= 1, or -1/None for all cores, got {n}")
    return n


def as_choice(value: Any, choices: tuple[str, ...], name: str) -> str:
    """Check that ``value`` is one of the strings in ``choices``."""
    if not isinstance(value, str) or value not in choices:
        expected = ", ".join(repr(c) for c in choices)
        raise ValueError(f"{name} must be one of {expected}, got {value!r}")
    return value


def as_nonnegative_float(value: Any, name: str) -> float:
    """Return ``value`` as a finite float >= 0."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number >= 0, got {_describe(value)}")
    v = float(value)
    if not np.isfinite(v) or v < 0:
        raise ValueError(f"{name} must be a finite number >= 0, got {v}")
    return v


def as_degrees(value: Any, name: str) -> float:
    """Return ``value`` as a float angle in degrees in ``[0, 180)``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not 0 <= value < 180:
        raise ValueError(f"{name} must be a number of degrees in [0, 180), got {_describe(value)}")
    return float(value)


def as_positive_int(value: Any, name: str) -> int:
    """Return ``value`` as an int >= 1."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an int >= 1, got {_describe(value)}")
    v = operator.index(value)
    if v < 1:
        raise ValueError(f"{name} must be >= 1, got {v}")
    return v


def as_levels(levels: Any, name: str = "levels") -> np.ndarray:
    """Quantile levels: an int ``N`` >= 1 (``1/N, ..., 1``) or a non-empty 1-D array in [0, 1]."""
    if isinstance(levels, numbers.Integral) and not isinstance(levels, bool):
        n = as_positive_int(levels, name)
        return np.arange(1, n + 1, dtype=np.float64) / n
    try:
        arr = np.asarray(levels, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an int or a sequence of numbers in [0, 1], got "
                        f"{_describe(levels)}") from None
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D sequence of quantile levels, got shape {arr.shape}")
    if not np.all((arr >= 0.0) & (arr <= 1.0)):
        raise ValueError(f"{name} must lie in [0, 1], got {arr[~((arr >= 0.0) & (arr <= 1.0))][0]}")
    return np.ascontiguousarray(arr)


def as_diagram(d: Any, name: str = "diagram") -> np.ndarray:
    """Return ``d`` as a float64 ``(m, 2)`` array of (birth, death) pairs: no NaN, finite
    births, deaths finite or +inf (essential classes); an empty input gives ``(0, 2)``."""
    try:
        a = np.asarray(d, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an (m, 2) array of (birth, death) pairs, got {_describe(d)}") from None
    if a.size == 0:
        a = a.reshape(0, 2)
    if a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"{name} must be an (m, 2) array of (birth, death) pairs, got shape {a.shape}")
    if np.isnan(a).any():
        raise ValueError(f"{name} contains NaN")
    if not np.isfinite(a[:, 0]).all():
        raise ValueError(f"{name} has an infinite birth: only deaths may be +inf (essential classes)")
    if (a[:, 1] == -np.inf).any():
        raise ValueError(f"{name} has a death at -inf: only deaths may be +inf (essential classes)")
    return a


def as_proba(proba: Any, n_vertices: int, min_classes: int = 0) -> np.ndarray:
    """``proba`` as float64, one row per vertex (and at least ``min_classes`` columns)."""
    P = np.asarray(proba, dtype=np.float64)
    if P.ndim != 2 or P.shape[0] != n_vertices or P.shape[1] < min_classes:
        raise ValueError(f"proba must have shape (n_vertices, n_classes) = ({n_vertices}, c), got {P.shape}")
    bad = ~np.isfinite(P)
    if bad.any():
        row = int(np.argmax(bad.any(axis=1)))
        raise ValueError(f"proba must be finite, got {P[row].tolist()} at row {row} "
                         f"({int(bad.any(axis=1).sum())} rows with NaN or inf)")
    return P


def as_int_labels(x: Any, name: str) -> np.ndarray:
    """``x`` as a 1-D int64 array of labels (integers, not booleans)."""
    arr = np.asarray(x)
    if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(f"{name} must be integer labels, got {describe(arr)}")
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {arr.shape}")
    return arr.astype(np.int64)


def as_class_labels(labels: Any, n_vertices: int, n_classes: int) -> np.ndarray:
    """``labels`` as int64, one per vertex, in ``[-1, n_classes)``."""
    lab = np.asarray(labels, dtype=np.int64)
    if lab.shape != (n_vertices,):
        raise ValueError(f"labels must have one label per vertex, shape ({n_vertices},), got shape {lab.shape}")
    if lab.size and (lab.min() < -1 or lab.max() >= n_classes):
        raise ValueError(f"labels must lie in [-1, {n_classes}), got values in [{lab.min()}, {lab.max()}]")
    return lab

