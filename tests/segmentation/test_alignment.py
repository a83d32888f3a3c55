"""Orienting the principal frame by the parts (align_frame)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import fast_segmenter as fast

import geodesic_tda as gt
from geodesic_tda.persistence import MeshGraph
from geodesic_tda.segmentation import (
    mesh_scale,
)
from geodesic_tda.segmentation.alignment import frame_columns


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
