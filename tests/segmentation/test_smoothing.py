"""Smoothing probabilities over the mesh, with and without crease weights."""

from __future__ import annotations

import numpy as np
import pytest
from strategies import strip

import geodesic_tda as gt
from geodesic_tda.persistence import MeshGraph
from geodesic_tda.segmentation import (
    crease_strength,
    smooth_probabilities,
)


@pytest.mark.parametrize("method,strength", [("vote", 0.9), ("crf", 1.0)])
def test_smoothing_repairs_noisy_predictions(humans, method, strength):
    lm = humans[0]
    y = lm.vertex_labels
    rng = np.random.default_rng(1)
    noisy = y.copy()
    flip = rng.random(y.size) < 0.25
    noisy[flip] = rng.integers(0, lm.n_parts, flip.sum())
    P = np.full((y.size, lm.n_parts), 0.1)
    P[np.arange(y.size), noisy] = 0.6
    P /= P.sum(axis=1, keepdims=True)
    before = (P.argmax(1) == y).mean()
    Q = smooth_probabilities(lm, P, method=method, n_iter=20, strength=strength)
    assert np.allclose(Q.sum(axis=1), 1.0)
    after = (Q.argmax(1) == y).mean()
    assert after >= before + 0.1, (before, after)
    assert np.array_equal(smooth_probabilities(lm, P, method="none").argmax(1), P.argmax(1))


def test_smoothing_errors(humans):
    P = np.ones((humans[0].n_vertices, 3)) / 3
    with pytest.raises(ValueError, match="proba must have shape"):
        smooth_probabilities(humans[0], P[:-1])
    with pytest.raises(ValueError, match="method must be one of"):
        smooth_probabilities(humans[0], P, method="gaussian")
    with pytest.raises(ValueError, match=r"strength must be in \[0, 1\)"):
        smooth_probabilities(humans[0], P, strength=1.0)
    with pytest.raises(ValueError, match="n_iter must be an int >= 0"):
        smooth_probabilities(humans[0], P, n_iter=-1)


def test_smoothing_moves_a_boundary_onto_a_crease():
    # a strip folded up by 90 degrees at x = 2; the probabilities change a little off the fold:
    # with crease weights the smoothed boundary settles on the fold, without them it stays
    V, F = strip(np.linspace(0, 4, 41))
    x = V[:, 0].copy()
    V[:, 2], V[:, 0] = np.maximum(x - 2, 0), np.minimum(x, 2)
    for cut in (1.85, 2.25):
        P = np.where((x < cut)[:, None], [0.7, 0.3], [0.3, 0.7])
        start = lambda Q: x[Q.argmax(axis=1) == 1].min()  # noqa: E731
        assert np.isclose(start(smooth_probabilities((V, F), P)), cut + 0.05)
        assert start(smooth_probabilities((V, F), P, crease=3.0)) in (2.0, 2.1)
    # the weights by the definition: exp(-crease * c / mean c) on each edge, c its ends' mean
    g = MeshGraph(gt.Mesh(V, F))
    c = crease_strength(g)
    ce = 0.5 * (c[g.edges[:, 0]] + c[g.edges[:, 1]])
    w = np.exp(-3.0 * ce / ce[ce > 0].mean()) / g.edge_lengths
    W = np.zeros((len(V), len(V)))
    W[g.edges[:, 0], g.edges[:, 1]] = W[g.edges[:, 1], g.edges[:, 0]] = w
    W /= W.sum(axis=1, keepdims=True)
    Q = P.copy()
    for _ in range(20):
        Q = 0.1 * P + 0.9 * W @ Q
    np.testing.assert_allclose(smooth_probabilities(g, P, crease=3.0), Q / Q.sum(axis=1, keepdims=True),
                               rtol=1e-10)
