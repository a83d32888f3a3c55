"""The segmenter's feature rows: the sorted-points vectorization, distance profiles, the per-vertex columns."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import fast_segmenter as fast
from reference import vertex_areas as reference_vertex_areas
from reference import weighted_profile
from scipy.sparse.csgraph import dijkstra

import geodesic_tda as gt
from geodesic_tda.persistence import MeshGraph
from geodesic_tda.segmentation import (
    PersistentPoints,
    VertexSegmenter,
    heat_features,
    mesh_scale,
    neighbourhood_features,
    signatures,
)


def _points_brute(d, K, E):
    ess = sorted(b for b, t in d if not np.isfinite(t))
    fin = [(b, t) for b, t in d if np.isfinite(t)]
    fin = sorted(fin, key=lambda p: -(p[1] - p[0]))  # stable: ties in input order
    row = [ess[i] if i < len(ess) else 0.0 for i in range(E)]
    for i in range(K):
        row += list(fin[i]) if i < len(fin) else [0.0, 0.0]
    return row


def test_persistent_points_vs_brute_force():
    rng = np.random.default_rng(0)
    diags = []
    for m in [0, 1, 3, 12, 30]:
        b = -rng.uniform(1, 5, m)
        d = b + rng.uniform(0, 1, m)
        pts = np.column_stack([b, d])
        if m:
            pts = np.vstack([[-6.0, np.inf], pts])
        diags.append(pts)
    ds = gt.DiagramSet.from_list(diags)
    for K, E in [(1, 1), (5, 0), (20, 2)]:
        got = PersistentPoints(n_points=K, n_essential=E).fit_transform(ds)
        want = np.array([_points_brute(d, K, E) for d in diags])
        assert np.allclose(got, want)
    rel = PersistentPoints(n_points=3, relative=True).fit_transform(ds)
    assert rel.shape == (5, 14)
    assert np.allclose(rel[1:, 7:] * 6.0, rel[1:, :7])


def test_persistent_points_errors():
    with pytest.raises(ValueError, match="n_points must be an int >= 1"):
        PersistentPoints(n_points=0).fit([np.zeros((0, 2))])
    with pytest.raises(TypeError, match="relative must be True or False"):
        PersistentPoints(relative="yes").fit([np.zeros((0, 2))])
    with pytest.raises(TypeError, match="PersistentPoints: X must be a DiagramSet"):
        PersistentPoints().fit(3)


@pytest.mark.parametrize("neighbourhood,weights", [((), "area"), ((2, 5), "area"), ((2, 5), None)])
def test_distance_profile_features(humans, neighbourhood, weights):
    # the profile columns are the SciPy distances' quantiles and mean over the diameter, each
    # vertex counting with its area (the default) or once
    lm = humans[0]
    kw = dict(smoothing="none", neighbourhood=neighbourhood, distance_profile=4, profile_weights=weights)
    seg = fast(**kw).fit(humans[:2])
    assert seg.n_features_ == (271 + 5 + 22 + 4 + 6) * (1 + len(neighbourhood))
    graph = MeshGraph(lm.mesh)
    sig = signatures(graph)
    d = dijkstra(graph.to_scipy(), indices=np.arange(0, graph.n_vertices, 97)) / mesh_scale(lm)
    levels = [0.25, 0.5, 0.75, 1.0]
    if weights is None:
        expected = np.column_stack([np.quantile(d, levels, axis=1).T, d.mean(axis=1)])
    else:
        w = reference_vertex_areas(lm.mesh.vertices, lm.mesh.faces)
        expected = np.array([weighted_profile(row, w, levels) for row in d])
    got = seg.vectors(seg.prepare_signatures(sig, graph))[::97, 271:276]
    np.testing.assert_allclose(got, expected, rtol=1e-12)
    b = fast(**kw).fit_signatures([signatures(m) for m in humans[:2]], [m.vertex_labels for m in humans[:2]],
                                  humans[:2])
    # fit/predict read the profiles off the diagrams' Dijkstra runs, fit_signatures and
    # predict_proba_signatures compute them apart: the same numbers, bit for bit (the engine's
    # runs are, and the other columns come from the same rows in batches of the same size)
    np.testing.assert_array_equal(seg.features(seg.prepare(humans[2])),
                                  seg.features(seg.prepare_signatures(signatures(humans[2]), humans[2])))
    # so the two fits train on the same rows, and trees grown on the same rows are the same
    np.testing.assert_array_equal(seg.predict_proba(humans[2]),
                                  b.predict_proba_signatures(signatures(humans[2]), humans[2]))
    assert (seg.predict(humans[2]) == humans[2].vertex_labels).mean() > 0.7


def test_area_profile_counts_stray_vertices_once(humans):
    # a vertex in no face has no area: it counts once, and the rest of the mesh as before
    lm = humans[0]
    seg = fast(smoothing="none", neighbourhood=()).fit(humans[:2])
    stray = gt.Mesh(np.vstack([lm.mesh.vertices, [[9.0, 9.0, 9.0]]]), lm.mesh.faces)
    with pytest.warns(UserWarning, match="component"):
        graph = MeshGraph(stray)
    X = seg.vectors(seg.prepare(graph))
    np.testing.assert_allclose(X[:-1], seg.vectors(seg.prepare(lm)), rtol=1e-12)
    np.testing.assert_array_equal(X[-1, 271:292], 0.0)  # its own distances: all 0
    with pytest.raises(ValueError, match="profile_weights must be 'area' or None, got str 'volume'"):
        fast(profile_weights="volume").fit(humans[:1])


def test_segmenter_heat_neighbourhood_columns(humans):
    # radii give heat_features of the vectors; steps the walks; the default is radii
    assert VertexSegmenter().neighbourhood == (0.016, 0.032)
    lm = humans[0]
    seg = fast(smoothing="none", neighbourhood=(0.02, 0.05)).fit(humans[:2])
    graph = MeshGraph(lm.mesh)
    sig = signatures(graph)
    prepared = seg.prepare_signatures(sig, graph)
    X = seg.vectors(prepared)
    np.testing.assert_allclose(seg.features(prepared), heat_features(graph, X, (0.02, 0.05)), rtol=1e-12)
    walk = fast(smoothing="none", neighbourhood=(2, 5)).fit(humans[:2])
    walked = walk.prepare_signatures(sig, graph)
    np.testing.assert_allclose(walk.features(walked), neighbourhood_features(graph, walk.vectors(walked), (2, 5)),
                               rtol=1e-12)
    assert (seg.predict(humans[2]) == humans[2].vertex_labels).mean() > 0.7


def test_features_are_kept_for_the_same_fitted_vectorizer(humans):
    # a prepared mesh keeps its last feature rows with the state of the vectorizer they came
    # from: a frozen vectorizer fit again gives the same rows without recomputing them; a
    # refitted one (another state) recomputes them
    from sklearn.frozen import FrozenEstimator

    from geodesic_tda.segmentation import default_vectorizer

    lm = humans[2]
    vec = default_vectorizer().fit(signatures(humans[0]))
    a = fast(vectorizer=FrozenEstimator(vec)).fit(humans[:2])
    b = fast(vectorizer=FrozenEstimator(vec), random_state=1).fit(humans[:2])
    prepared = a.prepare(lm)
    X = a.features(prepared)
    assert b.features(prepared) is X and not X.flags.writeable
    np.testing.assert_array_equal(X, a.averaging(prepared)(a.vectors(prepared)))
    c = fast().fit(humans[:2])  # the default vectorizer, fit on other samples
    Y = c.features(prepared)
    assert Y is not X and Y.shape == X.shape
    np.testing.assert_array_equal(Y, c.averaging(prepared)(c.vectors(prepared)))


# -- averages over a mesh signed at a sample of its vertices ------------------------------
@pytest.fixture(scope="module")
def humanoid():
    from geodesic_tda.datasets import make_humanoid

    return make_humanoid(2000, seed=3)


@pytest.mark.parametrize("block", [1, 3, 5, 64])
def test_sampled_averages_in_blocks_equal_the_whole_arrays(humanoid, block):
    # average(X[rows])[signed] brute force, for the walk averages and a heat-like linear map
    from geodesic_tda.geometry import nearest_seed, spread_sample
    from geodesic_tda.segmentation.features import sampled_averages

    graph = MeshGraph(humanoid.mesh)
    signed = spread_sample(graph, 60)
    rows = nearest_seed(graph, signed)
    X = np.random.default_rng(3).normal(size=(len(signed), 7))
    M = np.random.default_rng(4).normal(size=(graph.n_vertices, graph.n_vertices)) / graph.n_vertices
    for average in (lambda Y: neighbourhood_features(graph, Y, (2, 5)),
                    lambda Y: np.hstack([Y, M @ Y])):
        want = average(X[rows])[signed]
        got = sampled_averages(average, X, rows, signed, block=block)
        assert got.shape == want.shape
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def test_a_sample_where_every_vertex_is_signed_has_the_complete_meshs_features(humanoid):
    # the sampled route (each vertex holding its own row) against the complete one
    import dataclasses

    from sklearn.ensemble import ExtraTreesClassifier

    from geodesic_tda.datasets import make_humanoid_dataset

    train = make_humanoid_dataset(2, n_vertices=1200, seed=4)
    seg = VertexSegmenter(classifier=ExtraTreesClassifier(40, random_state=0), train_size=300,
                          random_state=0, n_jobs=1, distance_profile=5).fit(train)
    graph = MeshGraph(humanoid.mesh)
    every = np.arange(graph.n_vertices)
    sample = dataclasses.replace(seg.prepare(graph, every), vertex_map=every)
    assert sample.sampled and sample.covers_mesh
    want = seg.features(seg.prepare_signatures(signatures(graph), graph))
    np.testing.assert_allclose(seg.features(sample), want, rtol=0, atol=1e-12)
