"""TopologicalVector: the definition, and GUDHI's order dependence."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from vectorize_helpers import close, gudhi_quiet, random_diagrams

from geodesic_tda import vectorize as V

G = pytest.importorskip("gudhi.representations")



# ----------------------------------------------------------------------------------------------
# TopologicalVector: the definition, and GUDHI's order dependence
# ----------------------------------------------------------------------------------------------
def brute_topological_vector(diagram, threshold):
    values = []
    for p, q in itertools.combinations(np.asarray(diagram, float), 2):
        dist = max(abs(p[0] - q[0]), 0.0 if p[1] == q[1] else abs(p[1] - q[1]))
        values.append(min(dist, (p[1] - p[0]) / 2, (q[1] - q[0]) / 2))
    values = sorted(values, reverse=True)[:threshold]
    return np.array(values + [0.0] * (threshold - len(values)))


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("threshold", [1, 10, 50])
def test_topological_vector_is_the_definition(seed, threshold):
    X = random_diagrams(seed, k=25, max_points=20)
    got = V.TopologicalVector(threshold=threshold).fit_transform(X)
    want = np.array([brute_topological_vector(d, threshold) for d in X])
    close(got, want)


def test_topological_vector_with_infinite_points_uses_extended_reals():
    X = random_diagrams(5, k=20, essential=True)
    X.append(np.array([[-3.0, np.inf], [-1.0, np.inf], [-2.0, -1.0]]))
    got = V.TopologicalVector(threshold=12).fit_transform(X)
    close(got, np.array([brute_topological_vector(d, 12) for d in X]))
    assert np.all(np.isfinite(got))
    # (essential, q) scores pers(q)/2; two essential points score |b_p - b_q|
    close(got[-1, :3], [2.0, 0.5, 0.5])


def test_topological_vector_threshold_minus_one_is_largest_diagram():
    X = [np.array([[0.0, 1.0], [0.0, 3.0], [1.0, 2.0]]), np.array([[0.0, 1.0]])]
    assert V.TopologicalVector(threshold=-1).fit_transform(X).shape == (2, 3)
    assert gudhi_quiet(G.TopologicalVector(threshold=-1), X).shape == (2, 3)


def test_topological_vector_does_not_depend_on_point_order_unlike_gudhi():
    a = np.array([[0.0, 1.0], [0.0, 10.0]])
    b = a[::-1].copy()
    ours = V.TopologicalVector(threshold=1)
    assert ours.fit_transform([a])[0, 0] == 0.5
    assert ours.fit_transform([b])[0, 0] == 0.5
    # GUDHI 3.13 computes min(||p_i - p_j||, pers(p_j)/2) for i < j only
    ga = gudhi_quiet(G.TopologicalVector(threshold=1), [a])[0, 0]
    gb = gudhi_quiet(G.TopologicalVector(threshold=1), [b])[0, 0]
    if ga == gb:
        pytest.fail(f"gudhi's TopologicalVector no longer depends on point order ({ga}): "
                    "update the note in the TopologicalVector docstring")
    assert {ga, gb} == {5.0, 0.5}


def test_topological_vector_matches_gudhi_when_points_sorted_by_persistence():
    # sorted by decreasing persistence, gudhi's min(dist, pers_j/2) with j > i is the definition
    X = random_diagrams(11, k=20)
    X = [d[np.argsort(d[:, 0] - d[:, 1], kind="stable")] for d in X]
    close(V.TopologicalVector().fit_transform(X), gudhi_quiet(G.TopologicalVector(), X))

