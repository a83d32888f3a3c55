"""The protocols (the metrics are tested in tests/evaluate/test_metrics.py)."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.ensemble import ExtraTreesClassifier

from geodesic_tda.datasets import LabeledMesh, make_humanoid_dataset
from geodesic_tda.evaluate import (
    ProtocolResult,
    across_meshes,
    format_table,
    leave_one_mesh_out,
    vertex_accuracy,
    within_mesh,
)
from geodesic_tda.persistence import MeshGraph
from geodesic_tda.segmentation import VertexSegmenter


@pytest.fixture(scope="module")
def humans():
    return make_humanoid_dataset(3, n_vertices=1000, seed=11)


def seg():
    # smaller neighbourhoods and smoothing than the defaults (tuned on 3k-15k-vertex meshes):
    # these humanoids have 1000 vertices, and the steps count edges
    return VertexSegmenter(classifier=ExtraTreesClassifier(30, random_state=0), train_size=200,
                           neighbourhood=(1, 4), smoothing_iter=20, smoothing_strength=0.9,
                           random_state=0, n_jobs=1)


def test_within_mesh(humans):
    res = within_mesh(humans[:2], seg(), train_fraction=0.1, random_state=0)
    assert isinstance(res, ProtocolResult) and len(res.scores) == 2
    for s, lm in zip(res.scores, humans):
        assert s.n_test == lm.n_vertices - round(0.1 * lm.n_vertices)
        assert s.confusion.sum() == s.n_test
        assert 0.6 < s.vertex_accuracy <= 1 and 0.6 < s.face_accuracy <= 1
    assert res.min <= res.mean
    text = format_table(res, confusion_matrix=True)
    assert "within-mesh" in text and "mean" in text and "upperarm" in text
    d = res.as_dict()
    assert d["mean_vertex_accuracy"] == res.mean and len(d["meshes"]) == 2


def test_leave_one_mesh_out_with_precomputed_diagrams(humans):
    diagrams = [MeshGraph(lm.mesh).diagrams() for lm in humans]
    a = leave_one_mesh_out(humans, seg())
    b = leave_one_mesh_out(humans, seg(), diagrams=diagrams)
    assert [s.vertex_accuracy for s in a.scores] == pytest.approx([s.vertex_accuracy for s in b.scores])
    assert a.mean > 0.5
    c = across_meshes(humans[1:], humans[:1], seg())
    assert c.scores[0].vertex_accuracy == pytest.approx(a.scores[0].vertex_accuracy)


def _fit_on_whole_meshes(s, meshes, labels=None):
    """``s`` fit as the protocols fit it: every mesh prepared whole, then ``fit_prepared``.
    (Without neighbourhood averages ``fit`` signs only the sampled vertices: their per-vertex
    columns are then computed in batches of another size, which BLAS may round apart in the
    last bit; prepared whole, the rows are the same numbers.)"""
    labels = [lm.vertex_labels for lm in meshes] if labels is None else labels
    return clone(s).fit_prepared([s.prepare(lm) for lm in meshes], labels)


@pytest.mark.parametrize("neighbourhood", [(1, 4), ()])
def test_protocols_with_distance_profiles_match_fit_and_predict(humans, neighbourhood):
    # the protocols compute each mesh's profiles once (from precomputed diagrams: apart, by
    # the engine, bit for bit the signatures' own): the same predictions as fitting the
    # training meshes and predicting the held-out one
    s = seg().set_params(distance_profile=5, neighbourhood=neighbourhood)
    diagrams = [MeshGraph(lm.mesh).diagrams() for lm in humans]
    for kw in ({}, {"diagrams": diagrams}):
        res = leave_one_mesh_out(humans, s, **kw)
        for i, score in enumerate(res.scores):
            pred = _fit_on_whole_meshes(s, humans[:i] + humans[i + 1:]).predict(humans[i])
            assert score.vertex_accuracy == vertex_accuracy(humans[i].vertex_labels, pred)
            if neighbourhood and i == 0 and not kw:  # fit prepares every vertex itself: that route
                assert np.array_equal(pred, clone(s).fit(humans[1:]).predict(humans[0]))
    w = within_mesh(humans[:1], s, train_fraction=0.1, random_state=0)
    n = humans[0].n_vertices
    train = np.sort(np.random.default_rng(0).choice(n, round(0.1 * n), replace=False))
    y = np.full(n, -1)
    y[train] = humans[0].vertex_labels[train]
    pred = _fit_on_whole_meshes(s.set_params(train_size=1.0), humans[:1], [y]).predict(humans[0])
    test = np.setdiff1d(np.arange(n), train)
    assert w.scores[0].vertex_accuracy == vertex_accuracy(humans[0].vertex_labels[test], pred[test])


def test_protocol_errors(humans):
    with pytest.raises(TypeError, match=r"meshes\[0\] must be a LabeledMesh"):
        within_mesh([humans[0].mesh])
    with pytest.raises(ValueError, match="train_fraction must be in"):
        within_mesh(humans[:1], seg(), train_fraction=1.0)
    with pytest.raises(ValueError, match="at least 2 meshes"):
        leave_one_mesh_out(humans[:1], seg())
    with pytest.raises(ValueError, match="got 2 meshes but 1 diagram sets"):
        leave_one_mesh_out(humans[:2], seg(), diagrams=[MeshGraph(humans[0].mesh).diagrams()])
    with pytest.raises(ValueError, match="must hold the diagram of every vertex"):
        within_mesh(humans[:1], seg(), diagrams=[MeshGraph(humans[0].mesh).diagrams([0, 1])])
    other = LabeledMesh(humans[1].mesh, humans[1].face_labels % 2, ("a", "b"))
    with pytest.raises(ValueError, match="share part names"):
        across_meshes([humans[0]], [other], seg())
    with pytest.raises(TypeError, match="segmenter must be a VertexSegmenter"):
        within_mesh(humans[:1], "forest")
    with pytest.raises(TypeError, match="result must be a ProtocolResult"):
        format_table({"mean": 1})
