"""spread_sample and nearest_seed: vertices spread over a surface, each vertex's nearest one."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse.csgraph as csgraph

import geodesic_tda as gt
from geodesic_tda.geometry import nearest_seed, spread_sample

pytestmark = pytest.mark.filterwarnings("ignore::geodesic_tda.persistence.SeveralComponentsWarning")


def grid(nx: int, ny: int, offset=(0.0, 0.0, 0.0)):
    """A flat nx-by-ny grid of unit squares, two triangles each."""
    V = np.array([[x, y, 0.0] for x in range(nx) for y in range(ny)]) + np.asarray(offset)
    F = []
    for x in range(nx - 1):
        for y in range(ny - 1):
            a = x * ny + y
            F += [[a, a + ny, a + 1], [a + 1, a + ny, a + ny + 1]]
    return V, np.array(F)


def test_spread_sample_covers_the_surface_evenly():
    V, F = grid(30, 30)
    for size in (10, 50, 200):
        s = spread_sample((V, F), size)
        assert 0.8 * size <= len(s) <= size
        assert np.array_equal(s, np.unique(s)) and s.dtype == np.int64
        # every vertex is near a sampled one: within about one cell of a grid of `size` cells
        d = np.sqrt(((V[:, None, :] - V[None, s, :]) ** 2).sum(axis=2)).min(axis=1)
        cell = 29.0 / np.sqrt(size)
        assert d.max() <= 1.5 * cell, (size, d.max(), cell)
    assert np.array_equal(spread_sample((V, F), V.shape[0]), np.arange(V.shape[0]))
    assert np.array_equal(spread_sample((V, F), 10**6), np.arange(V.shape[0]))


def test_spread_sample_does_not_depend_on_the_vertex_order():
    V, F = grid(25, 17)
    rng = np.random.default_rng(3)
    perm = rng.permutation(len(V))  # new vertex i is old vertex perm[i]
    inverse = np.argsort(perm)
    a = spread_sample((V, F), 40)
    b = spread_sample((V[perm], inverse[F]), 40)
    assert np.array_equal(np.sort(perm[b]), a)


def test_spread_sample_reaches_every_component():
    a, fa = grid(10, 10)
    b, fb = grid(3, 3, offset=(100.0, 0.0, 0.0))
    V, F = np.vstack([a, b]), np.vstack([fa, fb + len(a)])
    s = spread_sample((V, F), 1)
    assert len(s) == 2 and (s < len(a)).sum() == 1  # one per component
    with pytest.raises(ValueError, match="size must be >= 1"):
        spread_sample((V, F), 0)
    with pytest.raises(TypeError, match="size must be an int >= 1"):
        spread_sample((V, F), 2.5)


def test_nearest_seed_is_the_nearest_along_the_edges():
    lm = gt.datasets.make_humanoid(1000, seed=2)
    graph = gt.MeshGraph(lm.mesh)
    seeds = np.array([5, 90, 300, 301, 650])
    owner = nearest_seed(lm, seeds)
    D = csgraph.dijkstra(graph.to_scipy(), directed=False, indices=seeds)  # brute force: every seed
    best = D.min(axis=0)
    np.testing.assert_allclose(D[owner, np.arange(graph.n_vertices)], best)
    assert np.array_equal(owner[seeds], np.arange(len(seeds)))


def test_nearest_seed_falls_back_to_space_off_the_seeds_components():
    a, fa = grid(4, 4)
    b, fb = grid(3, 3, offset=(10.0, 0.0, 0.0))
    V, F = np.vstack([a, b]), np.vstack([fa, fb + len(a)])
    owner = nearest_seed((V, F), [0, 15])  # both seeds on the first grid
    assert set(owner[:16]) == {0, 1}
    # the second grid has no seed: its vertices take the nearest seed in space, vertex 15 at (3, 3)
    assert (owner[16:] == 1).all()
