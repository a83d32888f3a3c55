"""Helpers of the tests in tests/vectorize/: random diagrams, GUDHI run quietly, comparisons."""

from __future__ import annotations

import contextlib
import io

import numpy as np

__all__ = ["VECTORIZERS", "random_diagrams", "gudhi_quiet", "close", "weight_persistence", "weight_pi"]

VECTORIZERS = ["Landscape", "Silhouette", "PersistenceImage", "BettiCurve", "TopologicalVector"]


def random_diagrams(seed, k=40, max_points=12, empty_fraction=0.2, essential=False):
    """Random diagrams (birth < death), some empty, optionally with (b, inf) points."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(k):
        m = 0 if rng.random() < empty_fraction else int(rng.integers(1, max_points))
        b = rng.normal(size=m)
        d = b + rng.exponential(1.0, size=m)
        diag = np.column_stack([b, d])
        if essential and m:
            diag[rng.integers(m), 1] = np.inf
        out.append(diag)
    return out


def gudhi_quiet(est, X, method="fit_transform"):
    with contextlib.redirect_stdout(io.StringIO()):  # gudhi prints on degenerate ranges
        out = getattr(est, method)(X)
    return out if method == "fit" else np.asarray(out, dtype=float)


def close(a, b):
    np.testing.assert_allclose(np.asarray(a, float), np.asarray(b, float), rtol=1e-9, atol=1e-9)


def weight_persistence(p):
    return (p[1] - p[0]) ** 2


def weight_pi(p):
    return p[1]

