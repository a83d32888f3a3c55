"""VertexSegmenter: fitting, predicting, its parameters, errors and scikit-learn manners."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import fast_segmenter as fast
from sklearn.base import clone
from sklearn.model_selection import GridSearchCV, KFold
from sklearn.neighbors import KNeighborsClassifier
from sklearn.pipeline import make_pipeline

import geodesic_tda as gt
from geodesic_tda.persistence import MeshGraph
from geodesic_tda.segmentation import (
    VertexSegmenter,
    assign_branches,
    assign_regions,
    branch_counts,
    branch_layout_model,
    face_vote,
    keep_apart,
    region_counts,
    remove_islands,
    signatures,
)
from geodesic_tda.vectorize import DiagramSelector, Silhouette


def test_segmenter_assign_regions(humans):
    seg = fast(assign_regions=True).fit(humans[:2])
    expected = np.floor(np.median([region_counts(lm, lm.vertex_labels, lm.n_parts) for lm in humans[:2]],
                                  axis=0) + 0.5)
    np.testing.assert_array_equal(seg.region_counts_, expected)
    P = seg.predict_proba(humans[2])
    pred = seg.predict(humans[2])
    np.testing.assert_array_equal(pred, seg.classes_[P.argmax(axis=1)])
    np.testing.assert_allclose(P.sum(axis=1), 1.0)
    b = fast(assign_regions=True).fit_signatures([signatures(m) for m in humans[:2]],
                                                 [m.vertex_labels for m in humans[:2]], humans[:2])
    np.testing.assert_array_equal(b.region_counts_, seg.region_counts_)
    with pytest.raises(TypeError, match="assign_regions must be True or False"):
        fast(assign_regions="yes").fit(humans[:2])
    with pytest.raises(ValueError, match="assign_regions=True counts part regions on each mesh"):
        fast(neighbourhood=(), distance_profile=0, local_shape=False, global_frame=False, mesh_frame=False,
             assign_regions=True).fit_signatures([signatures(humans[0])], [humans[0].vertex_labels])


def test_segmenter_assign_regions_is_the_relabelling_of_its_probabilities(humans):
    # with the region assignment the only relabelling step, predict is assign_regions of the
    # smoothed probabilities: an invariant of the post-processing, so both runs use one fitted
    # classifier (a refit, or another step before or after, makes it a floating-point
    # coincidence). This prediction already has the training meshes' region counts; counts
    # allowing one lower arm and three hands make the step move a lower arm
    lm = humans[2]
    seg = fast(min_island=0.0, face_vote=False, patch_vote=False, assign_branches=False).fit(humans[:2])
    lower, hand = seg.part_names_.index("lowerarm"), seg.part_names_.index("hand")
    seg.region_counts_[[lower, hand]] += [-1, 1]
    P = seg.predict_proba(lm)
    P0 = seg.set_params(assign_regions=False).predict_proba(lm)
    moved = assign_regions(lm, P0, seg.region_counts_)
    assert (moved != P0.argmax(axis=1)).sum() > 20  # the step acts here: the test can fail
    np.testing.assert_array_equal(P.argmax(axis=1), moved)
    np.testing.assert_array_equal(np.sort(P, axis=1), np.sort(P0, axis=1))  # moved rows only swap two entries


def test_segmenter_face_vote(humans):
    # with the patch vote off, the face vote is the last step: predict is face_vote of the
    # probabilities without it, with one fitted classifier (see the region assignment's test)
    seg = fast(face_vote=True, patch_vote=False).fit(humans[:2])
    P = seg.predict_proba(humans[2])
    pred = seg.predict(humans[2])
    np.testing.assert_array_equal(pred, seg.classes_[P.argmax(axis=1)])
    Q = seg.set_params(face_vote=False).predict_proba(humans[2])
    voted = face_vote(humans[2], Q)
    assert (voted != Q.argmax(axis=1)).sum() > 5  # the rule moves vertices here: the test can fail
    np.testing.assert_array_equal(pred, seg.classes_[keep_apart(humans[2], Q.argmax(axis=1), voted)])
    np.testing.assert_array_equal(np.sort(P, axis=1), np.sort(Q, axis=1))  # moved rows only swap two entries
    joined = seg.set_params(face_vote=True, keep_apart=False).predict(humans[2])
    np.testing.assert_array_equal(joined, seg.classes_[voted])  # keep_apart=False: the vote as it is
    with pytest.raises(TypeError, match="face_vote must be True or False"):
        fast(face_vote=1).fit(humans[:2])


def test_segmenter_assign_branches(humans):
    seg = fast(assign_branches=True).fit(humans[:2])
    expected = [branch_counts(lm, lm.vertex_labels, lm.n_parts) for lm in humans[:2]]
    np.testing.assert_array_equal(seg.branch_counts_, np.floor(np.median([c for c, _ in expected], axis=0) + 0.5))
    assert seg.branch_purity_ == pytest.approx(np.mean([p for _, p in expected]))
    # bodies' branches hold several parts: below the purity bar, nothing changes
    assert seg.branch_purity_ < gt.segmentation.BRANCH_PURITY
    # the same fitted classifier without the step: the same code path, bit for bit
    P = seg.predict_proba(humans[2])
    np.testing.assert_array_equal(P, seg.set_params(assign_branches=False).predict_proba(humans[2]))
    # labels where every branch is one part (head, arms, legs; trunk the torso): it acts
    lm = humans[2]
    g = MeshGraph(lm.mesh)

    def whole_branches(m):
        b = gt.geometry.branch_of(m)
        return np.where(b >= 0, 1 + b % 2, 0)  # trunk 0, branches alternately 1 and 2

    ys = [whole_branches(m) for m in humans[:2]]
    seg = fast(assign_branches=True, smoothing="none", min_island=0.0, face_vote=False, assign_regions=False,
               patch_vote=False).fit(humans[:2], ys)
    assert seg.branch_purity_ == 1.0
    P = seg.predict_proba(g)
    pred = seg.predict(g)
    np.testing.assert_array_equal(pred, seg.classes_[P.argmax(axis=1)])
    np.testing.assert_allclose(P.sum(axis=1), 1.0)
    branch = gt.geometry.branch_of(g)
    for b in range(branch.max() + 1):  # one label per branch (no smoothing to blur its base)
        assert np.unique(pred[branch == b]).size == 1
    # the probabilities without the step, from the same fitted classifier (a refit would
    # compare two floating-point pipelines)
    P0 = seg.set_params(assign_branches=False).predict_proba(g)
    seg.set_params(assign_branches=True)
    from geodesic_tda.segmentation import attach_branch_parts

    def expected(model, **kw):  # the assignment, then the regions detached from their branches
        lab = assign_branches(g, P0, model.branch_counts_, **kw)
        own = np.array([lab[branch == b][0] for b in range(branch.max() + 1)])
        return model.classes_[attach_branch_parts(g, lab, branch, own)]

    assert (pred != seg.classes_[P0.argmax(axis=1)]).sum() > 20  # the step acts: the test can fail
    np.testing.assert_array_equal(pred, expected(seg, layout=seg.branch_layout_, layout_weight=0.2))
    np.testing.assert_array_equal(seg.branch_layout_, branch_layout_model(humans[:2], ys, 3))
    off = seg.set_params(branch_layout=0)  # the layout weight acts at prediction only
    np.testing.assert_array_equal(off.predict(g), expected(off))
    for bad in (-0.5, np.inf, "0.2", True):
        with pytest.raises(ValueError, match="branch_layout must be a finite number >= 0"):
            fast(branch_layout=bad).fit(humans[:2])
    with pytest.raises(TypeError, match="assign_branches must be True or False"):
        fast(assign_branches=1).fit(humans[:2])
    with pytest.raises(ValueError, match="assign_branches=True counts the parts of each mesh's branches"):
        fast(neighbourhood=(), distance_profile=0, local_shape=False, global_frame=False, mesh_frame=False,
             assign_regions=False, assign_branches=True).fit_signatures([signatures(humans[0])], [humans[0].vertex_labels])


def test_fit_predict_held_out_humanoid(humans):
    train, test = humans[:2], humans[2]
    seg = fast().fit(train)
    assert [t.size for t in seg.train_vertices_] == [400, 400]  # only these got signatures
    P = seg.predict_proba(test)
    assert P.shape == (test.n_vertices, seg.classes_.size)
    assert np.allclose(P.sum(axis=1), 1.0)
    pred = seg.predict(test)
    assert pred.shape == (test.n_vertices,)
    acc = (pred == test.vertex_labels).mean()
    assert acc > 0.7, acc  # chance (largest part) is about 0.3
    assert seg.score([test]) == pytest.approx(acc)
    assert isinstance(seg.predict([test, test]), list)


@pytest.mark.parametrize("neighbourhood", [(), (2, 5)])
def test_fit_equals_fit_signatures(humans, neighbourhood):
    a = fast(smoothing="none", neighbourhood=neighbourhood).fit(humans[:2])
    sigs = [signatures(lm) for lm in humans[:2]]
    b = fast(smoothing="none", neighbourhood=neighbourhood).fit_signatures(
        sigs, [lm.vertex_labels for lm in humans[:2]], humans[:2])
    for u, v in zip(a.train_vertices_, b.train_vertices_):
        assert np.array_equal(u, v)
    s = signatures(humans[2])
    assert np.allclose(a.predict_proba(humans[2]), b.predict_proba_signatures(s, humans[2]))
    # 21 points + 5 x 50 landscape values, then 20 quantiles and the mean of the distances,
    # then the 22 local shape columns, the 4 of the principal frame and the 6 of the mesh's own
    assert a.n_features_ == (271 + 21 + 22 + 4 + 6) * (1 + len(neighbourhood))


def test_unlabelled_vertices_are_never_trained_on(humans):
    lm = humans[0]
    y = np.full(lm.n_vertices, -1)
    keep = np.arange(0, lm.n_vertices, 5)
    y[keep] = lm.vertex_labels[keep]
    seg = fast(train_size=1.0).fit([lm], [y])
    assert np.array_equal(seg.train_vertices_[0], keep)


def test_balance_sample(humans):
    lm = humans[0]
    seg = fast(balance="sample", train_size=160).fit([lm])
    counts = np.bincount(lm.vertex_labels[seg.train_vertices_[0]], minlength=lm.n_parts)
    assert counts.max() <= 160 // lm.n_parts
    assert (counts == 160 // lm.n_parts).sum() >= lm.n_parts - 1
    fast(balance="weight").fit([lm])  # extra trees take sample_weight


def test_literature_pipeline_and_clone(humans):
    vec = make_pipeline(DiagramSelector(use=True), Silhouette(resolution=30))
    seg = VertexSegmenter(vectorizer=vec, classifier=make_pipeline(KNeighborsClassifier(5)),
                          train_size=300, random_state=0, smoothing=None, normalize="area")
    c = clone(seg)
    assert c.get_params()["vectorizer__silhouette__resolution"] == 30
    c.set_params(vectorizer__silhouette__resolution=20, smoothing_iter=5)
    assert seg.get_params()["vectorizer__silhouette__resolution"] == 30
    c.fit(humans[:1])
    # the features (and the 21 of the distance profile, the 22 of the local shape, the 4 of the
    # principal frame, the 6 of the mesh's own) and their averages at the 2 default scales
    assert c.n_features_ == (20 + 21 + 22 + 4 + 6) * 3
    assert c.vectorizer is not c.vectorizer_ and not hasattr(seg, "classifier_")


def test_grid_search(humans):
    seg = VertexSegmenter(classifier=KNeighborsClassifier(5), train_size=200, random_state=0,
                          smoothing_iter=5, n_jobs=1)
    gs = GridSearchCV(seg, {"smoothing": ["none", "vote"]}, cv=KFold(3))
    gs.fit(list(humans), [lm.vertex_labels for lm in humans])
    assert gs.best_params_["smoothing"] in ("none", "vote")
    assert np.all(np.isfinite(gs.cv_results_["mean_test_score"]))
    assert gs.cv_results_["mean_test_score"].max() > 0.5


def test_segmenter_island_removal(humans):
    # with island removal the only relabelling step, predict_proba is the smoothed
    # probabilities with the rows of remove_islands' moved vertices swapped: an invariant
    # of the post-processing, so both runs use one fitted classifier (no refit)
    lm = humans[2]
    seg = fast(min_island=0.05, assign_regions=False, assign_branches=False, face_vote=False,
               patch_vote=False, split_regions=False).fit(humans[:2])
    assert [s for s in seg.acting_steps() if s not in ("coverage", "exclusive", "smooth")] == ["islands"]
    P = seg.predict_proba(lm)
    lab = P.argmax(axis=1)
    assert np.array_equal(seg.predict(lm), seg.classes_[lab])
    assert np.array_equal(remove_islands(lm, lab, 0.05), lab)  # nothing small is left
    P0 = seg.set_params(min_island=0.0).predict_proba(lm)
    assert np.array_equal(remove_islands(lm, P0.argmax(axis=1), 0.05), lab)
    assert np.array_equal(np.sort(P, axis=1), np.sort(P0, axis=1))  # moved rows only swap two entries


def test_segmenter_relabelling_swaps_rows(humans):
    # with every relabelling step on (the defaults), each step swaps two entries of a
    # row, so the rows hold the smoothed probabilities, and predict is their argmax
    lm = humans[2]
    seg = fast().fit(humans[:2])
    P = seg.predict_proba(lm)
    assert np.array_equal(seg.predict(lm), seg.classes_[P.argmax(axis=1)])
    plain = seg.set_params(min_island=0.0, assign_regions=False, face_vote=False).predict_proba(lm)
    assert np.allclose(np.sort(P, axis=1), np.sort(plain, axis=1), rtol=0, atol=1e-12)


def test_segmenter_errors(humans):
    lm = humans[0]
    with pytest.raises(TypeError, match="wrap a single mesh in a list"):
        fast().fit(lm)
    with pytest.raises(ValueError, match="got 1 meshes but 2 label arrays"):
        fast().fit([lm], [lm.vertex_labels, lm.vertex_labels])
    with pytest.raises(ValueError, match="labels are required"):
        fast().fit([lm.mesh])
    with pytest.raises(ValueError, match=r"one label per vertex, shape \(1"):
        fast().fit([lm.mesh], [lm.vertex_labels[:-1]])
    with pytest.raises(ValueError, match="no labelled vertex"):
        fast().fit([lm.mesh], [np.full(lm.n_vertices, -1)])
    with pytest.raises(ValueError, match="train_size must be"):
        fast(train_size=0).fit([lm])
    with pytest.raises(ValueError, match="train_size must be"):
        fast(train_size=1.5).fit([lm])
    with pytest.raises(ValueError, match="balance must be"):
        fast(balance="equal").fit([lm])
    with pytest.raises(ValueError, match="smoothing must be one of"):
        fast(smoothing="median").fit([lm])
    with pytest.raises(ValueError, match=r"min_island must be a fraction of the vertex count in \[0, 1\)"):
        fast(min_island=1.5).fit([lm])
    with pytest.raises(ValueError, match="diagram_options may hold"):
        fast(diagram_options={"n_threads": 2}).fit([lm])
    with pytest.raises(ValueError, match="needs a classifier whose fit takes sample_weight"):
        fast(classifier=KNeighborsClassifier(), balance="weight").fit([lm])
    with pytest.raises(ValueError, match="was normalized with 'area'"):
        fast(neighbourhood=(), distance_profile=0, local_shape=False, global_frame=False, mesh_frame=False,
             assign_regions=False, assign_branches=False).fit_signatures([signatures(lm, normalize="area")],
                                                                        [lm.vertex_labels])
    seg = fast(train_size=100, neighbourhood=()).fit([lm])
    with pytest.raises(ValueError, match="island removal need the signatures of every vertex"):
        seg.predict_proba_signatures(signatures(lm, [0, 1, 2]), lm)
    with pytest.raises(ValueError, match="neighbourhood must be increasing ints >= 1"):
        fast(neighbourhood=(0, 4)).fit([lm])
    for bad in [(0.05, 4), (0.05, 0.02), (0.5, 1.5)]:  # mixed, decreasing, a radius past the diameter
        with pytest.raises(ValueError, match=r"or increasing floats in \(0, 1\) \(heat diffusion radii"):
            fast(neighbourhood=bad).fit([lm])
    with pytest.raises(TypeError, match="neighbourhood must be a tuple"):
        fast(neighbourhood=4).fit([lm])
    sig = signatures(lm)
    with pytest.raises(ValueError, match="pass the meshes"):
        fast().fit_signatures([sig], [lm.vertex_labels])
    with pytest.raises(ValueError, match="1 signature sets and 2 meshes"):
        fast().fit_signatures([sig], [lm.vertex_labels], [lm, lm])
    with pytest.raises(ValueError, match="must hold the signature of every vertex"):
        fast().fit_signatures([signatures(lm, [0, 1, 2])], [lm.vertex_labels[:3]], [lm])
    seg = fast(train_size=100).fit([lm])
    with pytest.raises(ValueError, match="averages features over each mesh: pass the mesh"):
        seg.predict_proba_signatures(sig)
    with pytest.raises(ValueError, match="distance_profile must be an int >= 0"):
        fast(distance_profile=-1).fit([lm])
    with pytest.raises(ValueError, match="distance_profile must be an int >= 0"):
        fast(distance_profile=2.5).fit([lm])
    with pytest.raises(ValueError, match="distance_profile=4 reads distances on each mesh: pass the meshes"):
        fast(neighbourhood=(), distance_profile=4).fit_signatures([sig], [lm.vertex_labels])
    profiled = fast(train_size=100, neighbourhood=(), distance_profile=4).fit([lm])
    with pytest.raises(ValueError, match="distance_profile=4 reads distances on each mesh: pass the mesh"):
        profiled.predict_proba_signatures(sig)
    with pytest.raises(ValueError, match="must hold the signature of every vertex"):
        seg.predict_proba_signatures(signatures(lm, [0, 1, 2]), lm)


def test_max_vertices_works_on_a_decimated_copy(humans, tmp_path):
    # a mesh above max_vertices is signed and classified on its quadric-decimated copy; the
    # probabilities reach every vertex through the collapse map and are post-processed there
    from geodesic_tda.evaluate import prepare_cached
    from geodesic_tda.geometry import decimate
    from geodesic_tda.segmentation.features import majority_labels

    seg = fast(max_vertices=700).fit(humans[:2])
    lm = humans[2]
    prepared = seg.prepare(lm)
    dec = decimate(lm.mesh, 700)
    assert prepared.graph.n_vertices == dec.n_vertices and prepared.complete
    np.testing.assert_array_equal(prepared.vertex_map, dec.vertex_map)
    assert prepared.mesh_graph.n_vertices == lm.n_vertices
    whole = clone(seg).set_params(max_vertices=None)  # the copy (701 vertices) as it is
    direct = seg.classify(seg.features(whole.prepare(dec.mesh)))
    np.testing.assert_array_equal(seg.classify_prepared(prepared), direct[dec.vertex_map])
    P = seg.predict_proba(lm)
    assert P.shape == (lm.n_vertices, seg.classes_.size)
    np.testing.assert_array_equal(P, seg.postprocess(lm, direct[dec.vertex_map]))
    assert (seg.predict(lm) == lm.vertex_labels).mean() > 0.7
    # training rows are the copies' vertices, each with the majority label of its vertices
    train = humans[0]
    small = seg.prepare(train)
    y = majority_labels(train.vertex_labels, small.vertex_map, small.graph.n_vertices)
    assert set(seg.train_vertices_[0]) <= set(range(small.graph.n_vertices)) and (y >= 0).all()
    # a mesh no bigger than max_vertices is prepared as it is; the cache keeps the copy
    assert fast(max_vertices=10_000).prepare(lm).vertex_map is None
    a = prepare_cached(seg, lm, tmp_path)
    b = prepare_cached(seg, lm, tmp_path)
    np.testing.assert_array_equal(b.vertex_map, a.vertex_map)
    np.testing.assert_array_equal(b.graph.mesh.faces, a.graph.mesh.faces)
    np.testing.assert_array_equal(seg.predict_proba_prepared(b), P)
    for bad in (3, 1.5, True):
        with pytest.raises(ValueError, match="max_vertices must be an int >= 4 or None"):
            fast(max_vertices=bad).fit(humans[:1])


def test_signature_budget_signs_a_spread_sample(humans, tmp_path):
    # a mesh above signature_budget N is signed at N**2 // n vertices spread over it; every vertex
    # holds the row of its nearest signed vertex for the neighbourhood averages and for the
    # probabilities, which are post-processed over the mesh itself
    from geodesic_tda.evaluate import prepare_cached
    from geodesic_tda.geometry import heat_features, nearest_seed, spread_sample
    from geodesic_tda.segmentation import signed_count

    seg = fast(signature_budget=900).fit(humans[:2])
    lm = humans[2]
    k = signed_count(lm.n_vertices, 900)
    assert k == 900**2 // lm.n_vertices < 900
    prepared = seg.prepare(lm)
    signed = spread_sample(lm, k)
    assert prepared.sampled and prepared.covers_mesh and not prepared.complete
    np.testing.assert_array_equal(prepared.basepoints, signed)
    np.testing.assert_array_equal(prepared.vertex_map, nearest_seed(lm, signed))
    whole = clone(seg).set_params(signature_budget=None)
    direct = whole.prepare(lm, signed)  # the same rows, signed one by one
    assert prepared.signatures == direct.signatures
    np.testing.assert_array_equal(prepared.columns, direct.columns)
    # the averages: over the whole mesh, each vertex with its nearest signed vertex's row
    V = seg.vectors(prepared)
    scale = prepared.signatures.metadata["scale"]
    expected = heat_features(lm, V[prepared.vertex_map], seg.neighbourhood, scale=scale)[signed]
    X = seg.features(prepared)
    np.testing.assert_allclose(X, expected, rtol=1e-12, atol=1e-12)
    P = seg.classify(X)[prepared.vertex_map]
    np.testing.assert_array_equal(seg.classify_prepared(prepared), P)
    np.testing.assert_array_equal(seg.predict_proba(lm), seg.postprocess(lm, P))
    assert (seg.predict(lm) == lm.vertex_labels).mean() > 0.7
    # training rows are signed vertices, with their own labels
    for train, chosen in zip(humans[:2], seg.train_vertices_):
        assert set(chosen) <= set(spread_sample(train, signed_count(train.n_vertices, 900)))
    # a mesh no bigger than the budget is signed whole, and cached as without it
    assert fast(signature_budget=lm.n_vertices).prepare(lm).vertex_map is None
    prepare_cached(whole, lm, tmp_path)
    files = sorted(p.name for p in tmp_path.iterdir())
    big = prepare_cached(fast(signature_budget=10_000), lm, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == files and big.vertex_map is None
    a = prepare_cached(seg, lm, tmp_path)
    b = prepare_cached(seg, lm, tmp_path)
    assert b.sampled and a.signatures == b.signatures
    np.testing.assert_array_equal(b.vertex_map, a.vertex_map)
    np.testing.assert_array_equal(seg.predict_proba_prepared(b), seg.predict_proba(lm))
    # max_vertices, when it acts, comes first: the decimated copy is signed whole
    both = fast(signature_budget=300, max_vertices=700).fit(humans[:1])
    assert not both.prepare(lm).sampled and both.prepare(lm).complete
    for bad in (0, 2.5, True, "all"):
        with pytest.raises(ValueError, match="signature_budget must be an int >= 1 or None"):
            fast(signature_budget=bad).fit(humans[:1])


def test_signed_count_keeps_the_cost_within_the_budget():
    from geodesic_tda.segmentation import signed_count

    for budget in (1, 7, 900, 9000):
        for n in (1, 5, 899, 900, 901, 1500, 25494, 10**6):
            k = signed_count(n, budget)
            assert 1 <= k <= n
            assert k == n if n <= budget else (k * n <= budget**2 or k == 1)
            if n > budget and budget**2 >= n:
                assert (k + 1) * n > budget**2  # the most that fit
    assert signed_count(25494, None) == 25494


def test_default_max_features_is_a_twentieth_and_at_least_the_square_root():
    from sklearn.ensemble import ExtraTreesClassifier

    from geodesic_tda.segmentation import default_max_features

    rng = np.random.default_rng(0)
    for n in (1, 2, 50, 399, 400, 401, 960, 5000):
        k = default_max_features(n)
        assert max(1, int(np.sqrt(n))) <= k <= n
        draws = [ExtraTreesClassifier(1, max_features=spec, random_state=0).fit(rng.random((6, n)), [0, 1] * 3)
                 .estimators_[0].max_features_ for spec in ("sqrt", 0.05)]  # what scikit-learn draws for each rule
        assert k == max(draws)


def test_fit_matches_part_names_across_meshes(humans):
    # meshes that order their part names differently train together: labels go by name
    from geodesic_tda.datasets import LabeledMesh

    a, b = humans[0], humans[1]
    order = list(reversed(b.part_names))
    relabel = np.array([order.index(n) for n in b.part_names])
    b2 = LabeledMesh(b.mesh, relabel[b.face_labels], order, vertex_labels=relabel[b.vertex_labels])
    plain = fast().fit([a, b])
    mixed = fast().fit([a, b2])
    assert plain.part_names_ == mixed.part_names_ == a.part_names
    np.testing.assert_array_equal(mixed.predict(humans[2]), plain.predict(humans[2]))
    # a name only one mesh has joins the vocabulary after the first mesh's names
    c = LabeledMesh(b.mesh, b.face_labels, [n if n != "foot" else "paw" for n in b.part_names], b.vertex_labels)
    seg = fast().fit([a, c])
    assert seg.part_names_ == a.part_names + ("paw",)
    assert set(seg.classes_) == set(range(len(a.part_names) + 1))


def test_segmenter_metric_fmm(humans):
    # metric="fmm": signatures, profiles and scale measured by fast marching; the graph of a
    # given MeshGraph of the other metric is rebuilt; signatures of the other metric refused
    from geodesic_tda.normalization import signatures as sigs

    seg = fast(metric="fmm").fit(humans[:2])
    lm = humans[2]
    prepared = seg.prepare(MeshGraph(lm.mesh))
    assert prepared.graph.metric == "fmm" and prepared.signatures.metadata["metric"] == "fmm"
    expected = sigs(MeshGraph(lm.mesh, metric="fmm"))
    assert prepared.signatures == expected
    assert (seg.predict(lm) == lm.vertex_labels).mean() > 0.7
    assert seg.prepare_params()["metric"] == "fmm" != fast().prepare_params()["metric"]
    with pytest.raises(ValueError, match="measures distances with metric='graph' but the segmenter has metric='fmm'"):
        seg.predict_proba_signatures(sigs(lm), lm)
    with pytest.raises(ValueError, match="metric must be one of 'graph', 'fmm'"):
        fast(metric="heat").fit(humans[:1])


def test_segmenter_split_regions_step(humans):
    # the split step acts between islands and regions, on the learnt region counts, and
    # like every relabelling only swaps two probabilities of a row
    lm = humans[2]
    seg = fast(split_regions=True, split_margin=0.7).fit(humans[:2])
    assert [s for s in seg.acting_steps() if s != "coverage"][:4] == ["smooth", "islands", "split", "regions"]
    P = seg.predict_proba(lm)
    plain = clone(seg).set_params(split_regions=False)
    plain.__dict__.update({k: v for k, v in seg.__dict__.items() if k.endswith("_")})
    Q = plain.predict_proba(lm)
    np.testing.assert_allclose(np.sort(P, axis=1), np.sort(Q, axis=1), rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match=r"split_margin must be a number in \(0, 1\]"):
        fast(split_regions=True, split_margin=0.0).fit(humans[:1])


def test_segmenter_merges_exclusive_names(humans):
    # two training meshes name the upper arm differently (class 2 on one, a new class 8 on
    # the other): the two names never occur together, so a prediction has at most one
    train = [humans[0], humans[1]]
    y0 = train[0].vertex_labels.copy()
    y1 = train[1].vertex_labels.copy()
    y1[y1 == 2] = 8
    seg = fast().fit([t.mesh for t in train], [y0, y1])
    assert seg.exclusive_[list(seg.classes_).index(2), list(seg.classes_).index(8)]
    assert seg.acting_steps()[:2] == ["coverage", "exclusive"]  # the coverage step comes first
    pred = seg.predict(humans[2].mesh)
    assert not ({2, 8} <= set(np.unique(pred).tolist()))
    plain = fast(merge_exclusive=False).fit([t.mesh for t in train], [y0, y1])
    assert "exclusive" not in plain.acting_steps() and not hasattr(plain, "exclusive_")
    # consistent names: nothing exclusive, the step does not act
    assert "exclusive" not in fast().fit(humans[:2]).acting_steps()
    with pytest.raises(TypeError, match="merge_exclusive must be True or False"):
        fast(merge_exclusive="yes").fit(humans[:1])


def test_segmenter_harmonizes_a_mesh_that_names_a_part_otherwise(humans):
    # two of five training meshes call the upper arm 8 and have no 2: each is cross-predicted
    # by meshes most of which call it 2, so both are trained as 2 and 8 is never predicted
    h0, h1, h2 = humans
    y1, y2 = h1.vertex_labels.copy(), h2.vertex_labels.copy()
    y1[y1 == 2] = 8
    y2[y2 == 2] = 8
    meshes = [h0.mesh, h1.mesh, h0.mesh, h2.mesh, h1.mesh]
    labels = [h0.vertex_labels, h1.vertex_labels, h0.vertex_labels, y2, y1]
    seg = fast(harmonize_names=True).fit(meshes, labels)
    assert seg.renamed_ == [{}, {}, {}, {8: 2}, {8: 2}]
    assert 8 not in seg.classes_.tolist()
    assert 8 not in np.unique(seg.predict(h1.mesh)).tolist()
    plain = fast(harmonize_names=False).fit(meshes, labels)
    assert 8 in plain.classes_.tolist() and plain.renamed_ == [{}] * 5
    # a name only one mesh uses is a part of its own there: its predictor never saw it
    alone = fast(harmonize_names=True).fit(meshes[:4], labels[:4])
    assert alone.renamed_ == [{}] * 4 and 8 in alone.classes_.tolist()
    # where every mesh uses every name it does nothing: the same model, bit for bit
    on = fast(harmonize_names=True).fit(humans[:2])
    off = fast(harmonize_names=False).fit(humans[:2])
    assert on.renamed_ == [{}, {}]
    np.testing.assert_array_equal(on.predict_proba(h2.mesh), off.predict_proba(h2.mesh))
    with pytest.raises(TypeError, match="harmonize_names must be True or False"):
        fast(harmonize_names=1).fit(humans[:1])


def test_keep_apart_guards_both_votes(humans, monkeypatch):
    # keep_apart=True passes the face vote's and the patch vote's labels through
    # relabel.keep_apart (with the labels before the step), and no other step's
    from geodesic_tda.segmentation import relabel

    seg = fast().fit(humans[:2])
    assert {"face vote", "patches"} <= set(seg.acting_steps())
    calls = []

    def spy(mesh, before, after, **kw):
        calls.append((before.copy(), after.copy()))
        return keep_apart(mesh, before, after, **kw)

    monkeypatch.setattr(relabel, "keep_apart", spy)
    P = seg.predict_proba(humans[2])
    assert len(calls) == 2
    # the patch vote starts from what the guarded face vote left
    np.testing.assert_array_equal(calls[1][0], keep_apart(humans[2], *calls[0]))
    np.testing.assert_array_equal(P.argmax(axis=1), keep_apart(humans[2], *calls[1]))
    calls.clear()
    seg.set_params(keep_apart=False).predict_proba(humans[2])
    assert not calls
    with pytest.raises(TypeError, match="keep_apart must be True or False"):
        fast(keep_apart="yes").fit(humans[:2])
