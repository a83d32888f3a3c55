"""Smoothing probabilities over the mesh, with and without crease weights."""

from __future__ import annotations

import numpy as np
import pytest
from strategies import strip

import geodesic_tda as gt
from geodesic_tda.persistence import MeshGraph
from geodesic_tda.segmentation import (
    assign_regions,
    crease_strength,
    face_vote,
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


def _log_domain_walk(graph, log_factor):
    """The walk's rows by definition: each vertex's softmax of log(1 / length) + log_factor
    over its edges (scipy's logsumexp), dense."""
    from scipy.special import logsumexp

    n, e = graph.n_vertices, graph.edges
    logw = np.log(1.0 / graph.edge_lengths) + log_factor
    W = np.zeros((n, n))
    for v in range(n):
        mine = np.flatnonzero((e[:, 0] == v) | (e[:, 1] == v))
        if mine.size:
            other = np.where(e[mine, 0] == v, e[mine, 1], e[mine, 0])
            W[v, other] = np.exp(logw[mine] - logsumexp(logw[mine]))
    return W


@pytest.mark.parametrize("crease", [3.0, 23.0, 60.0, 1e4])
def test_smoothing_on_a_knife_edge(crease):
    # on a knife edge the crease factors underflow (23: 1/degree overflowed into NaN before the
    # log-domain rows; 60: whole rows of zeros, the rim left unsmoothed): the smoothed
    # probabilities are finite, rows sum to 1, and equal the exact rows' iteration
    from strategies import knife_sheet

    from geodesic_tda.geometry import crease_log_factor, walk_matrix

    V, F = knife_sheet(30)
    graph = MeshGraph(V, F)
    lf = crease_log_factor(graph, crease)
    if crease >= 23.0:  # some rows' weights all underflow, or nearly (exp(-708) is the smallest double)
        assert lf.min() < -690
    W = walk_matrix(graph, lf).toarray()
    np.testing.assert_allclose(W, _log_domain_walk(graph, lf), rtol=1e-9, atol=1e-15)
    P = np.tile([0.7, 0.3], (len(V), 1))
    P[::7] = [0.2, 0.8]
    Q = smooth_probabilities(graph, P, crease=crease)
    assert np.isfinite(Q).all() and np.allclose(Q.sum(axis=1), 1.0)
    R = P.copy()
    for _ in range(20):
        R = 0.1 * P + 0.9 * (W @ R)
    np.testing.assert_allclose(Q, R / R.sum(axis=1, keepdims=True), rtol=1e-10)


def test_post_processing_refuses_non_finite_probabilities(humans):
    lm = humans[0]
    P = np.full((lm.n_vertices, 3), 1 / 3)
    P[5, 1] = np.nan
    for step in (lambda: smooth_probabilities(lm, P), lambda: face_vote(lm, P),
                 lambda: assign_regions(lm, P, [1, 1, 1])):
        with pytest.raises(ValueError, match=r"proba must be finite, got \[0.333.*nan.*\] at row 5"):
            step()

