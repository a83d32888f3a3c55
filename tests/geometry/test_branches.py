"""Branches: persistence-based clusters of the distance from the centre.

References: steepest-ascent pointers (persistence 0), the engine's H0 diagram of
the same function (prominent peaks), SciPy all-pairs distances (the centre),
and rigid motions / scaling (invariance).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse.csgraph import dijkstra

import geodesic_tda as gt
from geodesic_tda.datasets import make_humanoid
from geodesic_tda.geometry import branch_features, branch_labels, branch_names, shape_centre
from geodesic_tda.persistence import MeshGraph
from geodesic_tda.segmentation import mesh_scale


@pytest.fixture(scope="module")
def body():
    lm = make_humanoid(1500, seed=2)
    return lm, MeshGraph(lm.mesh)


def _ascent_tips(graph, f):
    """Follow each vertex to its highest higher neighbour (ties: smaller index), up to a peak."""
    A = graph.to_scipy().tocsr()
    up = np.arange(graph.n_vertices)
    for v in range(graph.n_vertices):
        nb = A.indices[A.indptr[v]:A.indptr[v + 1]]
        higher = nb[(f[nb] > f[v]) | ((f[nb] == f[v]) & (nb < v))]
        if higher.size:
            best = higher[f[higher] == f[higher].max()].min()
            up[v] = best
    tip = up.copy()
    for _ in range(graph.n_vertices):
        nxt = up[tip]
        if np.array_equal(nxt, tip):
            break
        tip = nxt
    return tip


def test_zero_persistence_is_steepest_ascent(body):
    lm, g = body
    rng = np.random.default_rng(0)
    for f in (g.distances([shape_centre(g)])[0], rng.random(lm.n_vertices)):
        tip, meet = branch_labels(g, f, 0.0)
        np.testing.assert_array_equal(tip, _ascent_tips(g, f))
        assert np.all(meet <= f[tip])


def test_infinite_persistence_is_one_cluster(body):
    lm, g = body
    f = g.distances([17])[0]
    tip, meet = branch_labels(g, f, 1e9)
    assert np.all(tip == np.argmax(f))
    assert np.all(meet == f.min())


def test_prominent_peaks_are_tips(body):
    # the engine's H0 diagram of -f (f = distance from the centre): every peak whose
    # prominence is at least the threshold is a tip, at the level the diagram says
    lm, g = body
    c = shape_centre(g)
    f = g.distances([c])[0]
    D = mesh_scale(g, "diameter")
    pairs = g.diagrams([c], essential="drop")[0]
    for tau in (0.02 * D, 0.05 * D, 0.1 * D):
        tip, meet = branch_labels(g, f, tau)
        tips = np.unique(tip)
        prominent = pairs[(pairs[:, 1] - pairs[:, 0]) >= tau]
        heights = np.sort(f[tips])
        for birth, death in prominent:
            k = np.flatnonzero(np.isclose(heights, -birth, rtol=0, atol=1e-12))
            assert k.size == 1
            t = tips[np.isclose(f[tips], -birth, rtol=0, atol=1e-12)][0]
            assert meet[tip == t][0] >= -death - 1e-12  # it first meets another no lower than its death
        assert tips.size >= 1 + len(prominent)
        assert np.argmax(f) in tips
    # on this body the branches are the head, two arms and two legs
    tip, _ = branch_labels(g, f, 0.05 * D)
    assert np.unique(tip).size == 5


def test_shape_centre_is_central(body):
    lm, g = body
    c = shape_centre(g)
    mean = dijkstra(g.to_scipy()).mean(axis=1)
    assert mean[c] <= 1.02 * mean.min()
    assert lm.vertex_labels[c] == lm.part_names.index("torso")


def test_branch_features_columns(body):
    lm, g = body
    D = mesh_scale(g, "diameter")
    B = branch_features(g)
    assert B.shape == (lm.n_vertices, len(branch_names()))
    c = shape_centre(g)
    f = g.distances([c])[0]
    tip, meet = branch_labels(g, f, 0.05 * D)
    np.testing.assert_allclose(B[:, 3], f[tip] / D)
    np.testing.assert_allclose(B[:, 4], (f[tip] - meet) / D)
    np.testing.assert_allclose(B[:, 6], f / D)
    np.testing.assert_allclose(B[np.unique(tip), 5], 1.0)  # a tip is at the end of its branch
    assert np.all(B[:, 5] <= 1.0 + 1e-12)
    frame = gt.geometry.frame_features(g, tip, scale=D)[:, :3]
    np.testing.assert_allclose(B[:, :3], frame)
    # rows of a subset are the rows of the whole: the same tips (exactly), their frame
    # coordinates through a matrix product, which BLAS may round apart for another number of
    # rows (OpenBLAS's Haswell kernels do for a single row)
    idx = np.array([5, 0, 333, 1200])
    sub = branch_features(g, idx)
    np.testing.assert_array_equal(sub[:, 3:], B[idx, 3:])
    np.testing.assert_allclose(sub[:, :3], B[idx, :3], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(branch_features(g, [0])[0, :3], B[0, :3], rtol=1e-12, atol=1e-14)  # not bit for bit on Haswell
    # the same arm: all its vertices share their tip's columns
    arm = lm.vertex_labels == lm.part_names.index("hand")
    assert np.unique(B[arm, 3]).size <= 2


def test_branch_features_invariance(body):
    lm, _ = body
    B = branch_features(lm)
    rng = np.random.default_rng(1)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(Q) < 0:
        Q[:, 0] *= -1
    moved = gt.Mesh(2.5 * lm.vertices @ Q.T + [1.0, -2.0, 3.0], lm.faces)
    np.testing.assert_allclose(branch_features(moved), B, atol=1e-9)


def test_branch_errors(body):
    lm, g = body
    with pytest.raises(ValueError, match="persistence must be a finite number >= 0"):
        branch_features(g, persistence=-1)
    with pytest.raises(ValueError, match="persistence must be a finite number >= 0"):
        branch_labels(g, np.zeros(lm.n_vertices), float("nan"))
    with pytest.raises(ValueError, match=rf"f must hold one finite value per vertex, shape \({lm.n_vertices},\), "
                                         r"got shape \(3,\)"):
        branch_labels(g, np.zeros(3), 0.1)
    with pytest.raises(ValueError, match="non-finite"):
        branch_labels(g, np.full(lm.n_vertices, np.inf), 0.1)
    with pytest.raises(IndexError, match=rf"centre must be in 0\.\.{lm.n_vertices - 1}"):
        branch_features(g, centre=10**6)
    with pytest.raises(ValueError, match="n_landmarks"):
        shape_centre(g, 0)
    with pytest.raises(ValueError, match="scale must be a finite number > 0"):
        branch_features(g, scale=0.0)


def test_branch_features_on_several_components():
    # a second, far component: its vertices count as at distance 0 from the centre
    a = make_humanoid(1000, seed=1)
    v = np.vstack([a.vertices, a.vertices + 100.0])
    f = np.vstack([a.faces, a.faces + a.n_vertices])
    with pytest.warns(gt.persistence.SeveralComponentsWarning):
        g = MeshGraph(gt.Mesh(v, f))
    B = branch_features(g, scale=1.0)
    assert np.all(np.isfinite(B))
    assert np.all(B[a.n_vertices:, 6] == 0.0)
    assert shape_centre(g) < a.n_vertices  # the first of two equal components


def test_branch_layout_against_scipy(body):
    from geodesic_tda.geometry import branch_layout, branch_of, shape_centre

    lm, g = body
    branch, dist = branch_layout(g)
    np.testing.assert_array_equal(branch, branch_of(g))
    k = int(branch.max()) + 1
    assert dist.shape == (k, k) and k == 5
    # each base: the branch's vertex nearest the centre (ties: the smaller index), found by a loop
    f = dijkstra(g.to_scipy(), indices=[shape_centre(g)])[0]
    bases = []
    for b in range(k):
        members = np.flatnonzero(branch == b)
        bases.append(members[np.argmin(f[members])])
    d = dijkstra(g.to_scipy(), indices=bases)[:, bases]
    off = ~np.eye(k, dtype=bool)
    np.testing.assert_allclose(dist, d / np.median(d[off]), rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(dist, dist.T)
    assert np.median(dist[off]) == pytest.approx(1.0)
    # free of scale and of rigid motions
    R = np.linalg.qr(np.random.default_rng(0).normal(size=(3, 3)))[0]
    moved = MeshGraph(gt.Mesh(3.0 * lm.mesh.vertices @ R.T + 1.0, lm.mesh.faces))
    b2, d2 = branch_layout(moved)
    np.testing.assert_array_equal(b2, branch)
    np.testing.assert_allclose(d2, dist, rtol=1e-9)
    # two branches (the strip's ends); one at a persistence above the peaks': no layout
    strip = ([[i, j, 0] for i in range(5) for j in range(2)],
             [[2 * i, 2 * i + 2, 2 * i + 1] for i in range(4)] + [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(4)])
    b3, d3 = branch_layout(strip)
    assert b3.max() == 1 and d3.tolist() == [[0.0, 1.0], [1.0, 0.0]]
    b4, d4 = branch_layout(strip, persistence=10.0)
    assert (b4 == -1).all() and d4.shape == (0, 0)
