"""The batch kernels: numpy stand-ins against the C++ ones, thread counts, long image rows,
argument checks."""

from __future__ import annotations

import numpy as np
import pytest
from vectorize_helpers import close, gudhi_quiet, random_diagrams, weight_persistence, weight_pi

from geodesic_tda import DiagramSet
from geodesic_tda import vectorize as V
from geodesic_tda.vectorize import batch

G = pytest.importorskip("gudhi.representations")



# ----------------------------------------------------------------------------------------------
# the C++ kernels: numpy stand-ins, thread counts, long image rows, argument checks
# ----------------------------------------------------------------------------------------------
needs_kernels = pytest.mark.skipif(batch.KERNELS is None, reason="geodesic_tda._core is not built")
KERNEL_CASES = [("Landscape", {"num_landscapes": 3, "resolution": 31}),
                ("Landscape", {"sample_range": [np.nan, -5.0], "resolution": 6}),  # unsorted grid
                ("Silhouette", {"weight": weight_persistence}),
                ("PersistenceImage", {"bandwidth": 0.2, "weight": weight_pi, "resolution": [9, 40]})]


@needs_kernels
@pytest.mark.parametrize("name, params", KERNEL_CASES, ids=lambda x: x if isinstance(x, str) else "")
def test_numpy_kernels_agree_with_the_cpp_ones(monkeypatch, name, params):
    X = random_diagrams(21, k=30, max_points=40, essential=name == "PersistenceImage")
    est = getattr(V, name)(**params).fit(X)
    cpp = est.transform(X)
    monkeypatch.setattr(batch, "KERNELS", None)
    close(est.transform(X), cpp)
    close(est.transform(DiagramSet.from_list(X)), cpp)


@needs_kernels
def test_cpp_kernels_do_not_depend_on_the_thread_count():
    ds = DiagramSet.from_list(random_diagrams(22, k=600, max_points=30, empty_fraction=0.1))
    grid = np.linspace(-2.0, 3.0, 50)
    w = np.linspace(0.5, 2.0, ds.n_pairs)
    xs, ys = np.linspace(-2.0, 2.0, 12), np.linspace(0.0, 3.0, 17)
    runs = []
    for n_threads in (1, 2, 5):
        runs.append([batch.KERNELS.landscapes(ds.pairs, ds.offsets, grid, 4, n_threads),
                     batch.KERNELS.silhouettes(ds.pairs, ds.offsets, w, grid, n_threads),
                     batch.KERNELS.persistence_images(ds.pairs, ds.offsets, w, xs, ys, 0.4, n_threads)])
    for run in runs[1:]:
        for a, b in zip(run, runs[0]):
            np.testing.assert_array_equal(a, b)


def test_persistence_image_with_long_rows_matches_gudhi():
    # rows far longer than the diagrams' spread, and a small bandwidth (values underflow)
    X = random_diagrams(23, k=6, max_points=15, empty_fraction=0.0)
    for params in [{"resolution": [300, 200]}, {"resolution": [120, 90], "bandwidth": 0.02}]:
        close(V.PersistenceImage(**params).fit_transform(X),
              gudhi_quiet(G.PersistenceImage(**params), X))


@needs_kernels
@pytest.mark.parametrize(
    "call, match",
    [
        (lambda K: K.landscapes(np.zeros((3, 3)), np.array([0, 3]), np.zeros(2), 1),
         r"pairs must have shape \(N, 2\).*\(3, 3\)"),
        (lambda K: K.landscapes(np.zeros((3, 2)), np.array([0, 2]), np.zeros(2), 1),
         "offsets\\[-1\\] must be the number of pairs 3, got 2"),
        (lambda K: K.landscapes(np.zeros((3, 2)), np.array([1, 3]), np.zeros(2), 1),
         "offsets\\[0\\] must be 0"),
        (lambda K: K.landscapes(np.zeros((3, 2)), np.array([0, 2, 1, 3]), np.zeros(2), 1),
         "offsets must be non-decreasing"),
        (lambda K: K.landscapes(np.zeros((3, 2)), np.array([0, 3]), np.array([1.0, 0.0]), 1),
         "grid must be non-decreasing"),
        (lambda K: K.landscapes(np.zeros((3, 2)), np.array([0, 3]), np.zeros(2), 0),
         "num_landscapes must be >= 1, got 0"),
        (lambda K: K.silhouettes(np.zeros((3, 2)), np.array([0, 3]), np.ones(2), np.zeros(2)),
         "weights must have one entry per pair"),
        (lambda K: K.silhouettes(np.zeros((3, 2)), np.array([0, 3]), np.ones(3),
                                 np.array([0.0, np.nan])), "grid contains nan at index 1"),
        (lambda K: K.persistence_images(np.zeros((3, 2)), np.array([0, 3]), np.ones(3),
                                        np.zeros((2, 2)), np.zeros(2), 1.0), "xs must be 1-D"),
        (lambda K: K.persistence_images(np.zeros((3, 2)), np.array([0, 3]), np.ones(3),
                                        np.zeros(2), np.zeros(2), -1.0),
         "bandwidth must be a finite number > 0"),
    ],
)
def test_cpp_kernels_check_their_arguments(call, match):
    with pytest.raises(ValueError, match=match):
        call(batch.KERNELS)

