"""Branch counts, the branch layout model and the branch assignment, against brute force."""

from __future__ import annotations

import numpy as np
import pytest
from reference import assignment_cost

from geodesic_tda.persistence import MeshGraph
from geodesic_tda.segmentation import (
    assign_branches,
    branch_counts,
    branch_layout_model,
)


def test_branch_counts_and_assignment_brute_force(humans):
    import itertools

    from geodesic_tda.geometry import branch_of

    lm = humans[0]
    g = MeshGraph(lm.mesh)
    branch = branch_of(g)
    k = int(branch.max()) + 1
    assert k == 5  # head, two arms, two legs
    counts, purity = branch_counts(g, lm.vertex_labels, lm.n_parts)
    table = np.array([np.bincount(lm.vertex_labels[branch == b], minlength=lm.n_parts) for b in range(k)])
    np.testing.assert_array_equal(counts, np.bincount(table.argmax(axis=1), minlength=lm.n_parts))
    assert purity == pytest.approx(table.max(axis=1).sum() / table.sum())
    assert 0.3 < purity < 0.8  # limbs hold several parts
    # the assignment: brute force over every labelling of the 5 branches with 3 labels
    rng = np.random.default_rng(4)
    P = rng.dirichlet(np.ones(3), lm.n_vertices)
    cap = np.array([1, 2, 0])
    got = assign_branches(g, P, cap, penalty=1.5)
    trunk = branch < 0
    np.testing.assert_array_equal(got[trunk], P[trunk].argmax(axis=1))
    size = np.bincount(branch[~trunk], minlength=k).astype(float)
    cost = np.array([-np.log(P[branch == b]).sum(axis=0) for b in range(k)])
    best = min(assignment_cost(size, cost, np.array(a), cap, 1.5) for a in itertools.product(range(3), repeat=k))
    mine = np.array([got[branch == b][0] for b in range(k)])
    for b in range(k):
        assert np.unique(got[branch == b]).size == 1
    assert assignment_cost(size, cost, mine, cap, 1.5) == pytest.approx(best, rel=1e-12)
    with pytest.raises(ValueError, match="counts must be 3 ints >= 0"):
        assign_branches(g, P, [1, 1])
    with pytest.raises(ValueError, match=r"labels must lie in \[-1, 2\)"):
        branch_counts(g, lm.vertex_labels, 2)


def _layout_cost(size, cost, labels_of_branches, counts, penalty, dist, mean, std, weight):
    """The assignment's cost plus the layout term, pair by pair."""
    total = assignment_cost(size, cost, labels_of_branches, counts, penalty)
    k = len(size)
    for i in range(k):
        for j in range(i + 1, k):
            a, b = labels_of_branches[i], labels_of_branches[j]
            z = (dist[i, j] - mean[a, b]) / std[a, b] if np.isfinite(mean[a, b]) else 3.0
            total += weight * size.mean() * np.log1p(z * z / 2)
    return total


def test_branch_layout_model_brute_force(humans):
    import itertools

    from geodesic_tda.geometry import branch_layout

    rng = np.random.default_rng(2)
    ys = [rng.integers(0, 4, lm.n_vertices) for lm in humans]
    ys[0][:50] = -1
    got = branch_layout_model(humans, ys, 4, spread=0.1)
    values = {}
    for lm, y in zip(humans, ys):
        branch, dist = branch_layout(lm)
        major = [np.bincount(y[(branch == b) & (y >= 0)], minlength=4).argmax() for b in range(branch.max() + 1)]
        for i, j in itertools.combinations(range(len(major)), 2):
            values.setdefault(tuple(sorted((major[i], major[j]))), []).append(dist[i, j])
    for a in range(4):
        for b in range(4):
            v = values.get(tuple(sorted((a, b))))
            if v is None:
                assert np.isnan(got[:, a, b]).all()
            else:
                assert got[0, a, b] == pytest.approx(np.mean(v), rel=1e-12)
                assert got[1, a, b] == pytest.approx(max(np.std(v), 0.1 * np.mean(v)), rel=1e-9)
    np.testing.assert_array_equal(got, got.transpose(0, 2, 1))
    with pytest.raises(ValueError, match="spread must be a number > 0"):
        branch_layout_model(humans, ys, 4, spread=0)
    with pytest.raises(ValueError, match="same length"):
        branch_layout_model(humans, ys[:2], 4)


def test_assign_branches_with_layout_brute_force(humans):
    import itertools

    from geodesic_tda.geometry import branch_layout

    lm = humans[0]
    g = MeshGraph(lm.mesh)
    branch, dist = branch_layout(g)
    k = int(branch.max()) + 1
    size = np.bincount(branch[branch >= 0], minlength=k).astype(float)
    rng = np.random.default_rng(7)
    n_classes = 4
    mean = np.abs(rng.normal(1.0, 0.4, (n_classes, n_classes)))
    mean = (mean + mean.T) / 2
    mean[0, 3] = mean[3, 0] = np.nan  # a pair never seen
    std = np.where(np.isfinite(mean), 0.2, np.nan)
    layout = np.stack([mean, std])
    cap = np.array([2, 1, 1, 1])
    for seed in range(4):
        P = np.random.default_rng(seed).dirichlet(np.ones(n_classes), lm.n_vertices)
        cost = np.array([-np.log(P[branch == b]).sum(axis=0) for b in range(k)])
        for weight in (0.05, 1.0):
            got = assign_branches(g, P, cap, layout=layout, layout_weight=weight, penalty=1.5)
            mine = np.array([got[branch == b][0] for b in range(k)])
            for b in range(k):
                assert np.unique(got[branch == b]).size == 1
            np.testing.assert_array_equal(got[branch < 0], P[branch < 0].argmax(axis=1))
            every = [_layout_cost(size, cost, np.array(a), cap, 1.5, dist, mean, std, weight)
                     for a in itertools.product(range(n_classes), repeat=k)]  # 4 ** 5: exact search
            assert _layout_cost(size, cost, mine, cap, 1.5, dist, mean, std, weight) == pytest.approx(min(every), rel=1e-12)
        # no weight: the plain assignment
        np.testing.assert_array_equal(assign_branches(g, P, cap, layout=layout, layout_weight=0.0),
                                      assign_branches(g, P, cap))
    # a strong layout overrules the probabilities: the true labels' layout against swapped probabilities
    y = np.where(branch >= 0, branch % n_classes, 0)
    truth = branch_layout_model([g], [y], n_classes)
    P = np.full((lm.n_vertices, n_classes), 0.1)
    P[np.arange(lm.n_vertices), y] = 0.7
    swap = np.array([0, 2, 1, 3])  # branches of labels 1 and 2 look like each other's
    P[branch >= 0] = P[branch >= 0][:, swap]
    free = np.array([k, k, k, k])
    assert (assign_branches(g, P, free)[branch >= 0] == swap[y[branch >= 0]]).all()
    fixed = assign_branches(g, P, free, layout=truth, layout_weight=50.0)
    assert (fixed[branch >= 0] == y[branch >= 0]).all()
    # beyond the search budget (here one candidate per branch): never worse than the plain assignment
    from geodesic_tda.segmentation.assignment import (
        _labelling_cost,
        _layout_search,
        assign_groups_from_cost,
    )

    cost = np.array([-np.log(P[branch == b]).sum(axis=0) for b in range(k)])
    small = _layout_search(cost, size, cap, 1.5, dist, layout, 1.0, budget=1)
    plain = assign_groups_from_cost(cost, size, cap, 1.5)
    both = _labelling_cost(np.vstack([small, plain]), cost, size, cap, 1.5, dist, layout, 1.0)
    assert both[0] <= both[1]
    with pytest.raises(ValueError, match=r"layout must be a \(2, 4, 4\) array"):
        assign_branches(g, P, free, layout=np.ones((4, 4)))
    with pytest.raises(ValueError, match="standard deviations > 0"):
        assign_branches(g, P, free, layout=np.stack([mean, np.zeros((4, 4))]))
    with pytest.raises(ValueError, match="layout_weight must be a finite number >= 0"):
        assign_branches(g, P, free, layout=layout, layout_weight=-1.0)
