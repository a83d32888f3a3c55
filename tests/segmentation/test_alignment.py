"""Orienting the frames by the parts: the principal frame (align_frame) and the training
meshes' own axes (orient_training)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import fast_segmenter as fast

import geodesic_tda as gt
from geodesic_tda.persistence import MeshGraph
from geodesic_tda.segmentation import (
    mesh_scale,
)
from geodesic_tda.segmentation.alignment import (
    frame_columns,
    orient_training_meshes,
    part_rotation,
    rotation_angle,
)
from geodesic_tda.segmentation.features import FeatureLayout


def test_align_frame_training_signs_are_a_consensus(humans):
    seg = fast(align_frame=True).fit(humans)
    cols = frame_columns(seg.feature_layout_)
    assert cols.shape == (3, 3) and (cols[:, 1:] - cols[:, :-1] == seg.n_features_ // 3).all()
    patterns = [np.array([a, b, c]) for a in (1, -1) for b in (1, -1) for c in (1, -1)]
    cents = []
    for lm, idx, s in zip(humans, seg.train_vertices_, seg.frame_signs_):
        graph = MeshGraph(lm.mesh)
        frame = gt.geometry.frame_features(graph, idx, scale=mesh_scale(graph, "diameter"))[:, :3]
        y = lm.vertex_labels[idx]
        c = np.array([frame[y == k].mean(axis=0) for k in seg.frame_classes_])
        cents.append((c, s))
    ref = np.mean([s * c for c, s in cents], axis=0)
    np.testing.assert_allclose(seg.frame_reference_, ref, atol=1e-12)
    for c, s in cents:  # each mesh's pattern is the nearest of the 8 to the mean (brute force)
        cost = [np.sum((p * c - ref) ** 2) for p in patterns]
        assert np.sum((s * c - ref) ** 2) == pytest.approx(min(cost), abs=1e-15)


def test_align_frame_undoes_flipped_axes(humans):
    seg = fast(align_frame=True).fit(humans[:2])
    graph = MeshGraph(humans[2].mesh)
    X = seg.features(seg.prepare(graph))
    cols = frame_columns(seg.feature_layout_)
    base = seg.classify(X)
    plain = seg.classifier_.predict_proba(X)
    for pattern in ([1, 1, -1], [-1, 1, 1], [-1, -1, 1], [-1, -1, -1]):
        Y = X.copy()
        flip = cols[np.array(pattern) < 0].ravel()
        Y[:, flip] = -Y[:, flip]
        assert not np.allclose(seg.classifier_.predict_proba(Y), plain)  # the flip matters
        np.testing.assert_array_equal(seg.classify(Y), base)
    with pytest.raises(ValueError, match="align_frame=True orients the frame coordinates of global_frame"):
        fast(align_frame=True, global_frame=False).fit(humans[:2])
    with pytest.raises(TypeError, match="align_frame must be True or False"):
        fast(align_frame="yes").fit(humans[:2])


def test_part_rotation_is_scipys_weighted_alignment():
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(3)
    for trial in range(20):
        cent = rng.normal(size=(7, 3))
        R = Rotation.random(random_state=trial).as_matrix()
        ref = cent @ R.T + 0.05 * rng.normal(size=cent.shape)
        w = rng.uniform(0.5, 3.0, size=7)
        cent[trial % 7] = np.nan  # an absent part is left out
        both = ~np.isnan(cent).any(axis=1)
        expected, _ = Rotation.align_vectors(ref[both], cent[both], weights=w[both])
        got = part_rotation(cent, ref, w)
        np.testing.assert_allclose(got, expected.as_matrix(), atol=1e-9)
        assert np.linalg.det(got) == pytest.approx(1.0)
        assert rotation_angle(got @ R.T) < 10.0
    assert rotation_angle(Rotation.from_rotvec([0, 0, np.pi / 3]).as_matrix()) == pytest.approx(60.0)
    # centroids near one line (the z axis) fix how the line is turned, not the turn about it
    line = np.array([[0.0, 0.0, -1.0], [0.01, 0.0, 0.5], [0.0, -0.01, 2.0], [0.0, 0.0, 1.0]])
    twist = Rotation.from_rotvec([0, 0, np.pi / 2]).as_matrix()
    np.testing.assert_allclose(part_rotation(line, line @ twist.T, np.ones(4), 0.2), np.eye(3), atol=0.01)
    tilt = Rotation.from_rotvec([np.pi / 6, 0, 0]).as_matrix()
    R = part_rotation(line, line @ (tilt @ twist).T, np.ones(4), 0.2)
    np.testing.assert_allclose(R @ [0.0, 0.0, 1.0], tilt @ [0.0, 0.0, 1.0], atol=0.02)
    assert rotation_angle(R) == pytest.approx(30.0, abs=1.0)  # the smallest turn of the line
    assert rotation_angle(part_rotation(line, line @ twist.T, np.ones(4), 0.0) @ twist.T) < 1.0  # Kabsch
    # fewer than three shared parts cannot fix a rotation: the identity
    two = np.full((4, 3), np.nan)
    two[:2] = rng.normal(size=(2, 3))
    np.testing.assert_array_equal(part_rotation(two, rng.normal(size=(4, 3)), np.ones(4)), np.eye(3))


def test_orient_training_meshes_undoes_a_turned_mesh():
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(0)
    layout = FeatureLayout((("signature", 2), ("mesh_frame", 6)), n_scales=1)
    centres = rng.normal(size=(5, 3))
    labels = [np.repeat(np.arange(5), 30) for _ in range(4)]
    base = [centres[y] + 0.1 * rng.normal(size=(y.size, 3)) for y in labels]
    normals = [rng.normal(size=(y.size, 3)) for y in labels]
    turn = Rotation.from_rotvec([np.pi / 2, 0.2, 0]).as_matrix()
    given = [np.eye(3), np.eye(3), np.eye(3), turn]  # three share an orientation, one is turned
    blocks = []
    for P, N, R in zip(base, normals, given):
        own = np.column_stack([rng.normal(size=(len(P), 2)), P @ R.T, N @ R.T])
        blocks.append(np.hstack([own, 0.5 * own]))  # an "average" block: a linear map of the first
    before = [B.copy() for B in blocks]
    rotations = orient_training_meshes(blocks, labels, layout)
    assert rotations.shape == (4, 3, 3)
    for k in range(3):
        assert rotation_angle(rotations[k]) < 5.0
    assert rotation_angle(rotations[3] @ turn) < 5.0  # the turned mesh is turned back
    for B, B0, R in zip(blocks, before, rotations):
        for k in range(2):
            pos, nrm = layout.columns("mesh_frame", k)[:3], layout.columns("mesh_frame", k)[3:]
            np.testing.assert_allclose(B[:, pos], B0[:, pos] @ R.T, atol=1e-12)
            np.testing.assert_allclose(B[:, nrm], B0[:, nrm] @ R.T, atol=1e-12)
        sig = layout.columns("signature", 0)
        np.testing.assert_array_equal(B[:, sig], B0[:, sig])  # the other columns are untouched
    # now the parts sit alike: every mesh's centroids near the first's
    pos = layout.columns("mesh_frame", 0)[:3]
    cents = [np.array([B[y == c][:, pos].mean(axis=0) for c in range(5)]) for B, y in zip(blocks, labels)]
    assert max(np.abs(c - cents[0]).max() for c in cents) < 0.1


def test_orient_training_fit_turns_a_turned_training_mesh(humans):
    from scipy.spatial.transform import Rotation

    turn = Rotation.from_rotvec([np.pi / 2, 0, 0]).as_matrix()
    lm = humans[1]
    turned = gt.datasets.LabeledMesh(gt.Mesh(lm.mesh.vertices @ turn.T, lm.mesh.faces), lm.face_labels,
                                     lm.part_names, vertex_labels=lm.vertex_labels)
    train = [humans[0], humans[2], lm, turned]
    seg = fast(orient_training=True).fit(train)
    angles = [rotation_angle(R) for R in seg.training_rotations_]
    assert max(angles[:3]) < 15.0, angles
    assert rotation_angle(seg.training_rotations_[3] @ turn) < 15.0
    assert not hasattr(fast(orient_training=False).fit(train), "training_rotations_")
    assert not hasattr(fast(orient_training=True, mesh_frame=False).fit(train), "training_rotations_")
    refit = seg.set_params(orient_training=False).fit(train)  # no rotations left from the earlier fit
    assert not hasattr(refit, "training_rotations_")


def test_orientation_scores_hold_out_folds_taken_as_given():
    from sklearn.neighbors import KNeighborsClassifier

    rng = np.random.default_rng(1)
    labels = [rng.integers(0, 3, size=n) for n in (40, 55, 30, 47)]
    given = [np.column_stack([y + 0.8 * rng.normal(size=y.size), rng.normal(size=y.size)]) for y in labels]
    turned = [B[:, ::-1].copy() for B in given]  # a "turn" that hides the label from the first column
    knn = KNeighborsClassifier(3)
    got = gt.segmentation.alignment.orientation_scores(knn, given, turned, labels, n_folds=2, max_rows=20)
    # by hand: folds {0, 2} and {1, 3}; 20 evenly spaced rows of each mesh
    rows = [np.unique(np.linspace(0, len(y) - 1, 20).astype(int)) for y in labels]
    expected = []
    for blocks in (given, turned):
        acc = []
        for test, train in (((0, 2), (1, 3)), ((1, 3), (0, 2))):
            clf = KNeighborsClassifier(3).fit(np.vstack([blocks[i][rows[i]] for i in train]),
                                              np.concatenate([labels[i][rows[i]] for i in train]))
            acc += [np.mean(clf.predict(given[i][rows[i]]) == labels[i][rows[i]]) for i in test]
        expected.append(np.mean(acc))
    assert got == pytest.approx(tuple(expected), abs=1e-12)
    assert got[0] > got[1] + 0.2  # the held-out meshes are predicted as given


@pytest.mark.parametrize("scores, turns", [((0.80, 0.70), False), ((0.70, 0.80), True), ((0.70, 0.705), False)])
def test_orient_training_auto_follows_the_inner_scores(humans, monkeypatch, scores, turns):
    from geodesic_tda.segmentation import alignment

    monkeypatch.setattr(alignment, "orientation_scores", lambda *a, **k: scores)
    auto = fast(orient_training="auto").fit(humans[:2])
    assert auto.orientation_scores_ == scores
    assert hasattr(auto, "training_rotations_") == turns
    same = fast(orient_training=turns).fit(humans[:2])  # the same fit, bit for bit
    np.testing.assert_array_equal(auto.predict_proba(humans[2]), same.predict_proba(humans[2]))
    with pytest.raises(TypeError, match="orient_training must be True, False or 'auto'"):
        fast(orient_training="always").fit(humans[:2])
