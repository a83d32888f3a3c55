"""Surface operators: the cotangent Laplacian, heat averages, walks along edges."""

from __future__ import annotations

import numpy as np
import pytest
from strategies import strip

import geodesic_tda as gt
from geodesic_tda.segmentation import (
    cotangent_laplacian,
    heat_features,
    mesh_scale,
    neighbourhood_features,
)


def _strip(xs):
    return gt.Mesh(*strip(xs))


def test_cotangent_laplacian_against_a_loop_over_the_angles(humans):
    lm = humans[0]
    V, F = lm.mesh.vertices, lm.mesh.faces
    n = lm.n_vertices
    L = np.zeros((n, n))
    for f in F:
        for k in range(3):
            i, j, o = f[k], f[(k + 1) % 3], f[(k + 2) % 3]
            a, b = V[i] - V[o], V[j] - V[o]
            angle = np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1))
            w = 0.5 / np.tan(angle)
            L[i, j] -= w
            L[j, i] -= w
            L[i, i] += w
            L[j, j] += w
    got = cotangent_laplacian(lm).toarray()
    np.testing.assert_allclose(got, L, atol=1e-9)
    assert np.linalg.eigvalsh(got).min() > -1e-9  # positive semi-definite
    # the Dirichlet energy of a linear function on a flat strip: its gradient squared times the area
    strip = _strip(np.linspace(0, 2, 9))
    x = strip.vertices[:, 0]
    assert np.isclose(x @ (cotangent_laplacian(strip) @ x), 2.0)


def test_heat_features_against_a_dense_solve(humans):
    lm = humans[0]
    X = np.random.default_rng(0).normal(size=(lm.n_vertices, 3))
    D = mesh_scale(lm)
    got = heat_features(lm, X, (0.02, 0.1))
    M = np.diag(lm.mesh.vertex_areas())
    L = cotangent_laplacian(lm).toarray()
    want = [X] + [np.linalg.solve(M + (r * D) ** 2 / 2 * L, M @ X) for r in (0.02, 0.1)]
    np.testing.assert_allclose(got, np.hstack(want), rtol=1e-8, atol=1e-10)
    # heat is conserved: the area-weighted sum of each column stays
    m = lm.mesh.vertex_areas()
    np.testing.assert_allclose(m @ got[:, 3:6], m @ X, rtol=1e-9)
    # wider radii smooth more
    assert got[:, 6:].std(axis=0).max() < got[:, 3:6].std(axis=0).min() < X.std(axis=0).min()
    np.testing.assert_array_equal(heat_features(lm, X, ()), X)
    # radius 0.05 of twice the diameter is radius 0.1 of it
    np.testing.assert_allclose(heat_features(lm, X, (0.05,), scale=2 * D)[:, 3:],
                               np.linalg.solve(M + (0.1 * D) ** 2 / 2 * L, M @ X), rtol=1e-8, atol=1e-10)
    with pytest.raises(ValueError, match="one row per vertex"):
        heat_features(lm, X[:-1])
    with pytest.raises(ValueError, match=r"radii must be increasing numbers in \(0, 1\)"):
        heat_features(lm, X, (0.1, 0.05))
    with pytest.raises(ValueError, match=r"radii must be increasing numbers in \(0, 1\)"):
        heat_features(lm, X, (4, 16.5))
    with pytest.raises(TypeError, match="radii must be a tuple"):
        heat_features(lm, X, 0.1)
    with pytest.raises(ValueError, match="scale must be a finite number > 0"):
        heat_features(lm, X, (0.1,), scale=0.0)


def test_heat_features_see_the_surface_not_the_triangulation():
    # a strip meshed 5 times finer on its left half, and an even one: heat averages of the
    # same function at the same points agree; walk averages (a number of edges) do not
    uneven = _strip(np.r_[np.linspace(0, 1, 51), np.linspace(1, 2, 11)[1:]])
    even = _strip(np.linspace(0, 2, 21))
    points = [(x, 0.5) for x in (0.6, 0.8, 1.0, 1.2, 1.4)]

    def at(mesh, values):
        idx = [int(np.argmin(np.hypot(mesh.vertices[:, 0] - x, mesh.vertices[:, 1] - y))) for x, y in points]
        return values[idx]

    step = lambda m: (m.vertices[:, :1] > 1.0).astype(float)  # noqa: E731
    h_uneven = at(uneven, heat_features(uneven, step(uneven), (0.1,))[:, 1])
    h_even = at(even, heat_features(even, step(even), (0.1,))[:, 1])
    np.testing.assert_allclose(h_uneven, h_even, atol=0.05)
    assert h_even[0] < h_even[2] < h_even[4] and 0.02 < h_even[1] and h_even[3] < 0.98  # it spreads
    w_uneven = at(uneven, neighbourhood_features(uneven, step(uneven), (16,))[:, 1])
    w_even = at(even, neighbourhood_features(even, step(even), (16,))[:, 1])
    assert np.abs(w_uneven - w_even).max() > 0.1


def test_neighbourhood_features_against_dense_powers(humans):
    lm = humans[0]
    v, n = lm.mesh.vertices, lm.n_vertices
    e = np.unique(np.sort(lm.faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0)
    A = np.zeros((n, n))
    A[e[:, 0], e[:, 1]] = A[e[:, 1], e[:, 0]] = 1.0 / np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1)
    W = A / A.sum(axis=1, keepdims=True)
    X = np.random.default_rng(0).normal(size=(n, 3))
    got = neighbourhood_features(lm, X, (1, 3))
    want = np.hstack([X, W @ X, np.linalg.matrix_power(W, 3) @ X])
    assert np.allclose(got, want)
    assert np.array_equal(neighbourhood_features(lm, X, ()), X)
    with pytest.raises(ValueError, match="one row per vertex"):
        neighbourhood_features(lm, X[:-1])
    with pytest.raises(ValueError, match="steps must be increasing ints >= 1"):
        neighbourhood_features(lm, X, (3, 1))
