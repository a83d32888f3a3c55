"""Crease strength: against a loop over the edges, on spheres, degenerate faces, errors."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import fast_segmenter as fast
from reference import vertex_folds

import geodesic_tda as gt
from geodesic_tda.segmentation import (
    cotangent_laplacian,
    crease_strength,
    mesh_scale,
    smooth_probabilities,
)


def test_crease_strength_against_a_loop_over_the_edges(humans):
    lm = humans[0]
    V, F = lm.mesh.vertices, lm.mesh.faces
    D = mesh_scale(lm)
    M = np.diag(lm.mesh.vertex_areas())
    L = cotangent_laplacian(lm).toarray()
    for convex in (0.2, 1.0, 0.0):
        c = vertex_folds(V, F, convex)
        want = np.linalg.solve(M + (0.01 * D) ** 2 / 2 * L, M @ c)
        np.testing.assert_allclose(crease_strength(lm, radius=0.01, convex=convex), np.maximum(want, 0),
                                   rtol=1e-8, atol=1e-12)
    # the humanoid has concave creases (armpits, crotch, neck), and its convex folds weigh less
    assert vertex_folds(V, F, 0.0).max() > 0
    assert (crease_strength(lm, convex=0.2) <= crease_strength(lm, convex=1.0) + 1e-15).all()
    # the winding does not matter: all faces reversed, or some of them (then with convex=1, the
    # sign of the enclosed volume being changed)
    np.testing.assert_allclose(crease_strength((V, F[:, ::-1])), crease_strength(lm), rtol=1e-9, atol=1e-15)
    flip = np.random.default_rng(0).random(len(F)) < 0.2
    mixed = np.where(flip[:, None], F[:, ::-1], F)
    np.testing.assert_allclose(crease_strength((V, mixed), convex=1.0), crease_strength(lm, convex=1.0),
                               rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(crease_strength(lm, scale=2 * D, radius=0.005), crease_strength(lm, radius=0.01),
                               rtol=1e-9, atol=1e-15)


def test_crease_strength_of_a_convex_and_a_dented_sphere():
    import trimesh

    sphere = trimesh.creation.icosphere(3)
    V, F = np.array(sphere.vertices, dtype=np.float64), np.array(sphere.faces, dtype=np.int64)
    np.testing.assert_array_equal(crease_strength((V, F), convex=0.0), 0.0)  # no concave edge
    assert crease_strength((V, F), convex=1.0).min() > 0
    dent = int(np.argmax(V[:, 2]))
    V[dent] *= 0.7  # pushed in: the edges of its ring fold concavely
    c = crease_strength((V, F), convex=0.0)
    ring = np.unique(F[(F == dent).any(axis=1)])
    far = V[:, 2] < 0
    assert c[ring].min() > 100 * c[far].max()
    assert c[ring].min() > 100 * crease_strength((V, F[:, ::-1]), convex=0.0)[far].max()


def test_crease_strength_of_degenerate_faces(degenerate_mesh):
    # faces with a repeated corner, a duplicated face: every side that is no edge is skipped,
    # an edge with three faces counts no fold; the loop over the edges agrees
    V, F = degenerate_mesh.vertices, degenerate_mesh.faces
    D = mesh_scale(degenerate_mesh)
    M = np.diag(degenerate_mesh.vertex_areas())
    L = cotangent_laplacian(degenerate_mesh).toarray()
    for convex in (0.2, 1.0):
        want = np.linalg.solve(M + (0.01 * D) ** 2 / 2 * L, M @ vertex_folds(V, F, convex))
        np.testing.assert_allclose(crease_strength(degenerate_mesh, radius=0.01, convex=convex),
                                   np.maximum(want, 0), rtol=1e-8, atol=1e-12)
    # the last vertex repeated (its side's key would be past every edge's)
    last = gt.Mesh(V, np.vstack([F, [[3, 3, 1]]]))
    assert np.isfinite(crease_strength(last)).all()


def test_crease_strength_errors(humans):
    lm = humans[0]
    with pytest.raises(ValueError, match=r"convex must be a number in \[0, 1\], got float 1.5"):
        crease_strength(lm, convex=1.5)
    for radius in (2.0, 0.0, "0.1", True):
        with pytest.raises(ValueError, match=r"radius must be a number in \(0, 1\) \(a fraction of the scale\)"):
            crease_strength(lm, radius=radius)
    with pytest.raises(ValueError, match="scale must be a finite number > 0"):
        crease_strength(lm, scale=-1.0)
    P = np.full((lm.n_vertices, 2), 0.5)
    with pytest.raises(ValueError, match="crease must be a finite number >= 0, got float -1.0"):
        smooth_probabilities(lm, P, crease=-1.0)
    for bad in (np.inf, -0.5, "3", None):
        with pytest.raises(ValueError, match="smoothing_crease must be a finite number >= 0"):
            fast(smoothing_crease=bad).fit(humans[:1])
