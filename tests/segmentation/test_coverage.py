"""The coverage step: each part kept within the share of the surface it covers on the training
meshes (gt.segmentation.coverage), checked against brute-force definitions."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import fast_segmenter as fast

from geodesic_tda.segmentation.coverage import MAX_BIAS, SLACK, coverage_ranges, fit_coverage


def share(P, w, c):
    return w[P.argmax(axis=1) == c].sum() / w.sum()


def test_coverage_ranges_are_the_least_and_most_share_of_meshes_that_have_the_class_widened():
    rng = np.random.default_rng(0)
    areas = [rng.uniform(0.5, 2.0, size=n) for n in (30, 45, 25)]
    index = [rng.integers(-1, 3, size=len(a)) for a in areas]
    index[1][index[1] == 2] = 0  # class 2 is missing on mesh 1: no constraint
    for slack in (0.0, 0.5, SLACK, 30.0):
        got = coverage_ranges(areas, index, 4, slack=slack)  # class 3 is on no mesh
        for c in range(4):
            shares = [sum(a[k] for k in range(len(a)) if i[k] == c) / sum(a) for a, i in zip(areas, index)]
            if all(s > 0 for s in shares):
                width = max(shares) - min(shares)
                expected = [max(min(shares) - slack * width, 0.0), min(max(shares) + slack * width, 1.0)]
                assert got[:, c] == pytest.approx(expected, abs=1e-12)
            else:
                assert got[:, c].tolist() == [0.0, 1.0]
        assert got[:, 2].tolist() == [0.0, 1.0] and got[:, 3].tolist() == [0.0, 1.0]
    assert coverage_ranges(areas, index, 4, slack=30.0)[:, :2].tolist() == [[0.0, 0.0], [1.0, 1.0]]


def probabilities(n, k, seed):
    rng = np.random.default_rng(seed)
    return rng.dirichlet(np.ones(k), size=n), rng.uniform(0.5, 1.5, size=n)


def test_a_class_within_its_range_leaves_the_probabilities_alone():
    P, w = probabilities(200, 3, 1)
    ranges = np.array([[0.0, 0.1, 0.0], [1.0, 0.9, 1.0]])
    assert fit_coverage(P, w, ranges) is P


def test_a_class_below_its_range_gains_the_rows_where_it_came_nearest():
    P, w = probabilities(500, 4, 2)
    c = 1
    lo = share(P, w, c) + 0.2
    got = fit_coverage(P, w, np.array([[0, lo, 0, 0], [1, 1, 1, 1]]))
    np.testing.assert_allclose(got.sum(axis=1), 1.0)
    assert (got >= 0).all()
    # brute force: rows by their ratio to the best other class, highest first; the fewest
    # that cover lo are the class's rows now
    ratio = P[:, c] / np.delete(P, c, axis=1).max(axis=1)
    order = np.argsort(-ratio, kind="stable")
    m = int(np.searchsorted(np.cumsum(w[order]) / w.sum(), lo)) + 1
    expected = np.zeros(len(P), dtype=bool)
    expected[order[:m]] = True
    np.testing.assert_array_equal(got.argmax(axis=1) == c, expected)
    assert share(got, w, c) >= lo
    # the other classes keep their order within each row: only column c was scaled
    others = np.delete(np.arange(4), c)
    np.testing.assert_array_equal(np.argsort(got[:, others], axis=1), np.argsort(P[:, others], axis=1))


def test_a_class_above_its_range_loses_the_rows_where_it_won_by_least():
    P, w = probabilities(500, 3, 3)
    c = 0
    hi = share(P, w, c) - 0.15
    got = fit_coverage(P, w, np.array([[0, 0, 0], [hi, 1, 1]]))
    ratio = P[:, c] / np.delete(P, c, axis=1).max(axis=1)
    order = np.argsort(-ratio, kind="stable")
    keep = int(np.searchsorted(np.cumsum(w[order]) / w.sum(), hi, side="right"))
    expected = np.zeros(len(P), dtype=bool)
    expected[order[:keep]] = True
    np.testing.assert_array_equal(got.argmax(axis=1) == c, expected)
    assert share(got, w, c) <= hi


def test_the_factor_is_bounded():
    P, w = probabilities(300, 3, 4)
    P[:, 2] = 0.0
    P /= P.sum(axis=1, keepdims=True)
    P[:5, 2] = np.exp(-MAX_BIAS - 1) * P[:5].max(axis=1)  # 5 rows beyond the largest factor's reach
    got = fit_coverage(P, w, np.array([[0, 0, 0.5], [1, 1, 1]]))
    assert share(got, w, 2) == 0.0  # it cannot reach its range: it stays short, nothing breaks
    assert np.isfinite(got).all()


def test_the_segmenter_keeps_a_suppressed_part_within_its_training_share(humans):
    seg = fast().fit(humans[:2])
    assert seg.coverage_.shape == (2, seg.classes_.size)
    assert (seg.coverage_[0] <= seg.coverage_[1]).all()
    assert "coverage" in seg.acting_steps()
    lm = humans[2]
    w = lm.mesh.vertex_areas()
    P = seg.classify_prepared(seg.prepare(lm.mesh))
    c = int(np.argmax(seg.coverage_[0]))  # the class with the largest least share
    P[:, c] *= 1e-3  # the classifier nearly never gives it
    P /= P.sum(axis=1, keepdims=True)
    off = seg.set_params(coverage=False)
    assert "coverage" not in off.acting_steps()
    before = share(off.postprocess(lm.mesh, P), w, c)
    after = share(seg.set_params(coverage=True).postprocess(lm.mesh, P), w, c)
    assert before < seg.coverage_[0, c] - 0.05
    assert after > before + 0.05
    with pytest.raises(TypeError, match="coverage must be True or False"):
        fast(coverage=1).fit(humans[:2])
