"""Trained segmenters kept on disk: a loaded model predicts bit for bit as the saved one, and
every file that is not a model this version reads is refused with a message naming why,
before anything is unpickled."""

from __future__ import annotations

import hashlib
import io
import json
import os
import platform

import joblib
import numpy as np
import pytest
import sklearn
from conftest import fast_segmenter
from sklearn.base import clone
from sklearn.ensemble import RandomForestClassifier

import geodesic_tda as gt
from geodesic_tda.segmentation import VertexSegmenter, default_max_features, persist
from geodesic_tda.segmentation.persist import (
    ModelFormatError,
    ModelVersionError,
    ModelVersionWarning,
    load_segmenter,
    read_model_header,
    save_segmenter,
)
from geodesic_tda.vectorize import DiagramSelector, Landscape

# the documented layout, written out here independently of the module
MAGIC = b"geodesic-tda model\n"


def versions(**changed):
    v = {"geodesic_tda": gt.__version__, "numpy": np.__version__, "scikit-learn": sklearn.__version__,
         "joblib": joblib.__version__, "python": platform.python_version()}
    v.update(changed)
    return v


def header(**changed):
    h = {"format": "geodesic-tda segmenter", "format_version": persist.FORMAT_VERSION, "versions": versions(),
         "class": "geodesic_tda.segmentation.estimator.VertexSegmenter", "classes": [0, 1], "n_features": 3}
    h.update(changed)
    return h


def pickled(obj) -> bytes:
    buf = io.BytesIO()
    joblib.dump(obj, buf)
    return buf.getvalue()


def write_model_file(path, head, payload: bytes):
    """A model file by hand: magic line, JSON header line, pickle, ``end <sha256> <bytes>``."""
    digest = hashlib.sha256(payload).hexdigest().encode()
    path.write_bytes(MAGIC + json.dumps(head).encode() + b"\n" + payload + b"\nend %s %020d\n" % (digest, len(payload)))
    return path


@pytest.fixture(scope="module")
def fitted(humans):
    return fast_segmenter().fit(humans[:2])


@pytest.fixture(scope="module")
def small():
    """A small humanoid to predict (predictions cost a signature per vertex)."""
    from geodesic_tda.datasets import make_humanoid

    return make_humanoid(1000, seed=3)


@pytest.fixture(scope="module")
def expected(fitted, small):
    return fitted.predict_proba(small)


@pytest.fixture(scope="module")
def model_file(fitted, tmp_path_factory):
    return fitted.save(tmp_path_factory.mktemp("model") / "humanoid.model")


def assert_same_segmenter(a, b):
    pa, pb = a.get_params(deep=False), b.get_params(deep=False)
    assert pa.keys() == pb.keys()
    for k in pa:
        if hasattr(pa[k], "get_params"):  # estimators: the same class with the same parameters
            assert type(pa[k]) is type(pb[k]) and repr(pa[k]) == repr(pb[k]), k
        else:
            assert pa[k] == pb[k], k
    for name in ("classes_", "region_counts_", "branch_counts_", "branch_layout_"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.branch_purity_ == b.branch_purity_
    assert a.feature_layout_ == b.feature_layout_
    assert a.n_features_ == b.n_features_
    assert len(a.train_vertices_) == len(b.train_vertices_)
    for u, v in zip(a.train_vertices_, b.train_vertices_):
        np.testing.assert_array_equal(u, v)


# -- round trips ---------------------------------------------------------------------------------
def test_round_trip_predicts_bit_for_bit(fitted, model_file, humans, small, expected):
    loaded = load_segmenter(model_file)
    assert loaded is not fitted and isinstance(loaded, VertexSegmenter)
    assert_same_segmenter(fitted, loaded)
    after = loaded.predict_proba(small)
    assert np.array_equal(after, expected)  # the same machine, the same versions: bit-identical
    np.testing.assert_array_equal(loaded.classes_[after.argmax(axis=1)], fitted.classes_[expected.argmax(axis=1)])
    # and stage by stage, on a mesh of the training set
    prepared = fitted.prepare(humans[1])
    X = fitted.features(prepared)
    assert np.array_equal(loaded.features(prepared), X)
    assert np.array_equal(loaded.classify(X), fitted.classify(X))


def test_the_front_door_and_the_method(fitted, tmp_path):
    assert gt.load_segmenter is load_segmenter
    path = tmp_path / "m.model"
    assert fitted.save(path) == path
    assert save_segmenter(fitted, str(tmp_path / "n.model")) == tmp_path / "n.model"
    assert path.read_bytes().startswith(MAGIC)
    # the same segmenter saved twice gives the same bytes (no time stamp, fixed compression)
    assert path.read_bytes() == (tmp_path / "n.model").read_bytes()


def test_round_trip_of_custom_vectorizer_and_classifier(humans, small, tmp_path):
    from sklearn.pipeline import make_pipeline

    vectorizer = make_pipeline(DiagramSelector(use=True), Landscape(num_landscapes=3, resolution=20))
    seg = fast_segmenter(vectorizer=vectorizer, classifier=RandomForestClassifier(15, random_state=1),
                         align_frame=True, branches=True, neighbourhood=(1, 2), smoothing="crf")
    seg.fit(humans[:2])
    before = seg.predict_proba(small)
    loaded = load_segmenter(seg.save(tmp_path / "custom.model"))
    assert_same_segmenter(seg, loaded)
    assert type(loaded.vectorizer_.steps[-1][1]) is Landscape
    for name in ("frame_classes_", "frame_reference_", "frame_signs_"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(seg, name), err_msg=name)
    assert np.array_equal(loaded.predict_proba(small), before)


def test_round_trip_of_the_default_classifier_and_extra_attributes(humans, small, tmp_path):
    seg = VertexSegmenter(train_size=200, random_state=3, n_jobs=1, assign_regions=False, split_regions=False,
                          neighbourhood=())
    seg.fit(humans[:2])
    seg.part_names_ = humans[0].part_names  # set by geodesic-tda train
    before = seg.predict_proba(small)
    loaded = load_segmenter(seg.save(tmp_path / "default.model"))
    assert loaded.part_names_ == humans[0].part_names
    assert not hasattr(loaded, "region_counts_")
    assert loaded.classifier_.n_estimators == 300
    assert loaded.classifier_.max_features == default_max_features(loaded.n_features_)
    assert np.array_equal(loaded.predict_proba(small), before)


def test_header_is_read_without_unpickling(fitted, model_file):
    h = read_model_header(model_file)
    assert h["format"] == "geodesic-tda segmenter" and h["format_version"] == 9
    assert h["versions"] == versions()
    assert h["class"] == "geodesic_tda.segmentation.estimator.VertexSegmenter"
    assert h["classes"] == fitted.classes_.tolist() and h["n_features"] == fitted.n_features_
    # the header is the second line, plain JSON
    lines = model_file.read_bytes().split(b"\n", 2)
    assert lines[0] + b"\n" == MAGIC and json.loads(lines[1]) == h


def test_the_module_constants_are_the_documented_layout():
    assert persist.MAGIC == MAGIC
    assert persist.FORMAT == "geodesic-tda segmenter" and persist.FORMAT_VERSION == 9
    # the class is named, not imported (the module sits below the estimator): the name must be right
    assert persist.SEGMENTER_CLASS == f"{VertexSegmenter.__module__}.{VertexSegmenter.__qualname__}"


# -- saving: what is refused, and atomic writes --------------------------------------------------
def test_save_refuses_what_is_not_a_fitted_segmenter(fitted, tmp_path):
    with pytest.raises(ValueError, match="segmenter is not fitted: call fit"):
        save_segmenter(fast_segmenter(), tmp_path / "m.model")
    with pytest.raises(ValueError, match="segmenter is not fitted"):
        fast_segmenter().save(tmp_path / "m.model")
    with pytest.raises(TypeError, match="segmenter must be a VertexSegmenter, got RandomForestClassifier"):
        save_segmenter(RandomForestClassifier(), tmp_path / "m.model")
    with pytest.raises(FileNotFoundError, match="directory .*nowhere.* does not exist"):
        fitted.save(tmp_path / "nowhere" / "m.model")
    assert os.listdir(tmp_path) == []


def test_a_failed_save_leaves_the_existing_file_untouched(fitted, tmp_path, monkeypatch):
    path = tmp_path / "m.model"
    path.write_bytes(b"the previous model")
    # a segmenter holding something that cannot be pickled: the pickle fails halfway
    broken = clone(fitted)
    broken.__dict__.update(fitted.__dict__)
    broken.callback_ = lambda: None
    with pytest.raises(Exception, match="lambda|pickle"):
        broken.save(path)
    assert path.read_bytes() == b"the previous model"
    assert sorted(os.listdir(tmp_path)) == ["m.model"]  # no temporary file left

    # a write that raises after some bytes went out
    def dump(obj, fh, **kwargs):
        fh.write(b"x" * 1000)
        raise OSError("disk full")

    monkeypatch.setattr(persist.joblib, "dump", dump)
    with pytest.raises(OSError, match="disk full"):
        fitted.save(path)
    assert path.read_bytes() == b"the previous model"
    assert sorted(os.listdir(tmp_path)) == ["m.model"]


# -- loading: every file that is not a model this version reads ----------------------------------
def test_load_refuses_files_that_are_not_models(tmp_path):
    with pytest.raises(FileNotFoundError, match="model file .*none.model.* not found"):
        load_segmenter(tmp_path / "none.model")
    with pytest.raises(ModelFormatError, match="is a directory, not a model file"):
        load_segmenter(tmp_path)
    text = tmp_path / "labels.txt"
    text.write_text("head\n1 2 3\n")
    with pytest.raises(ModelFormatError, match=r"labels.txt' is not a geodesic-tda model: its first bytes are b'head"):
        load_segmenter(text)
    npz = tmp_path / "d.npz"
    np.savez(npz, a=np.arange(3))
    with pytest.raises(ModelFormatError, match=r"not a geodesic-tda model: .*\(a zip or numpy .npz archive\)"):
        load_segmenter(npz)
    empty = tmp_path / "empty.model"
    empty.write_bytes(b"")
    with pytest.raises(ModelFormatError, match="not a geodesic-tda model: its first bytes are b''"):
        load_segmenter(empty)
    for compress in (0, 3):  # a pickle of something else, plain or zlib-compressed
        other = tmp_path / f"other{compress}.joblib"
        joblib.dump({"weights": np.ones(3)}, other, compress=compress)
        with pytest.raises(ModelFormatError, match=r"not a geodesic-tda model: .*\(a plain pickle or joblib file"):
            load_segmenter(other)
    # even a pickle of a fitted segmenter is not a model file: it has no header to check
    seg = tmp_path / "seg.joblib"
    joblib.dump(fast_segmenter(), seg)
    with pytest.raises(ModelFormatError, match="not a geodesic-tda model"):
        load_segmenter(seg)


def test_load_refuses_truncated_and_damaged_files(model_file, tmp_path):
    data = model_file.read_bytes()
    head_end = data.index(b"\n", len(MAGIC)) + 1
    cuts = {"in the header": len(MAGIC) + 10, "after the header": head_end, "in the pickle": head_end + 500,
            "in the last line": len(data) - 30, "the last byte": len(data) - 1}
    for where, n in cuts.items():
        cut = tmp_path / "cut.model"
        cut.write_bytes(data[:n])
        expected = "has a damaged header" if where == "in the header" else "is truncated or has bytes added"
        with pytest.raises(ModelFormatError, match=expected):
            load_segmenter(cut)
    grown = tmp_path / "grown.model"
    grown.write_bytes(data + b"\n")
    with pytest.raises(ModelFormatError, match="is truncated or has bytes added"):
        load_segmenter(grown)
    flipped = bytearray(data)
    flipped[head_end + len(data[head_end:]) // 2] ^= 0xFF
    bad = tmp_path / "flipped.model"
    bad.write_bytes(bytes(flipped))
    with pytest.raises(ModelFormatError, match="is damaged \\(its checksum does not match\\)"):
        load_segmenter(bad)
    not_json = tmp_path / "not_json.model"
    not_json.write_bytes(MAGIC + b"{not json\n" + data[head_end:])
    with pytest.raises(ModelFormatError, match="has a damaged header"):
        load_segmenter(not_json)


def test_load_refuses_other_formats_and_versions_before_unpickling(tmp_path):
    # garbage where the pickle should be: every refusal below comes before unpickling it
    garbage = b"\x80\x05this is not a pickle"
    with pytest.raises(ModelVersionError, match="model of format version 1; this geodesic-tda .* reads format "
                                                "version 9: load it with the geodesic-tda that saved it \\(9.9\\)"):
        load_segmenter(write_model_file(tmp_path / "f1.model", header(format_version=1,
                                                                      versions=versions(geodesic_tda="9.9")), garbage))
    with pytest.raises(ModelFormatError, match="holds a 'geodesic-tda transfer', not a 'geodesic-tda segmenter'"):
        load_segmenter(write_model_file(tmp_path / "t.model", header(format="geodesic-tda transfer"), garbage))
    with pytest.raises(ModelVersionError, match=f"was saved by geodesic-tda 0.0.1, this is {gt.__version__}: "
                                                "train it again"):
        load_segmenter(write_model_file(tmp_path / "v.model", header(versions=versions(geodesic_tda="0.0.1")),
                                        garbage))
    assert issubclass(ModelVersionError, ModelFormatError) and issubclass(ModelFormatError, ValueError)
    # with every check passed, the garbage is unpickled, and fails with the versions named
    with pytest.raises(ModelFormatError, match="could not be unpickled .*saved with numpy"):
        load_segmenter(write_model_file(tmp_path / "g.model", header(), garbage))


def test_load_refuses_a_model_file_of_something_else(fitted, tmp_path):
    with pytest.raises(ModelFormatError, match="holds dict .*, not a VertexSegmenter"):
        load_segmenter(write_model_file(tmp_path / "d.model", header(), pickled({"weights": [1, 2]})))
    with pytest.raises(ModelFormatError, match="holds an unfitted VertexSegmenter"):
        load_segmenter(write_model_file(tmp_path / "u.model", header(), pickled(fast_segmenter())))
    # a segmenter saved by code whose class had other parameters
    old = clone(fitted)
    old.__dict__.update(fitted.__dict__)
    del old.smoothing_crease
    with pytest.raises(ModelVersionError, match=r"without the parameters \['smoothing_crease'\]"):
        load_segmenter(write_model_file(tmp_path / "o.model", header(), pickled(old)))


def test_other_dependency_versions_warn_and_load(fitted, small, expected, tmp_path):
    path = write_model_file(tmp_path / "w.model", header(versions=versions(numpy="1.0.0", joblib="0.1")),
                            pickled(fitted))
    with pytest.warns(ModelVersionWarning, match=r"saved with numpy 1.0.0 \(now .*\), joblib 0.1 \(now .*\)"):
        loaded = load_segmenter(path)
    assert np.array_equal(loaded.predict_proba(small), expected)


def test_a_hand_written_model_file_loads(fitted, small, expected, tmp_path):
    # the layout of the module docstring is the whole format: a file written by hand loads
    path = write_model_file(tmp_path / "hand.model", header(), pickled(fitted))
    assert np.array_equal(load_segmenter(path).predict_proba(small), expected)
