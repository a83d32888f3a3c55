"""``geodesic-tda segment``: the labels written equal the library's prediction; every bad
argument is one line."""

from __future__ import annotations

import re
import struct

import numpy as np
import pytest
from cli_helpers import MODEL_OPTIONS, PNG_MAGIC, assert_usage_error, run, write_off

from geodesic_tda.datasets import make_humanoid


def test_segment_round_trip(capsys, labelled_humanoids, tmp_path):
    from geodesic_tda.datasets import (
        LabeledMesh,
        face_to_vertex_labels,
        read_face_labels,
        vertex_to_face_labels,
    )
    from geodesic_tda.segmentation import VertexSegmenter

    root, meshes = labelled_humanoids
    out_labels, png = tmp_path / "2_pred.txt", tmp_path / "2.png"
    code, out, err = run(capsys, "segment", "--train", f"{root / '0.off'}:{root / '0_labels.txt'}",
                         "--train", root / "1.off", "--predict", root / "2.off", "-o", out_labels,
                         "--truth", root / "2_labels.txt", "--png", png, "--train-size", 300, "--seed", 7)
    assert code == 0, err
    target = meshes[2]
    got, names = read_face_labels(out_labels, target.n_faces, target.part_names)
    # the same as the library with the same parameters, trained on the vertex labels that the
    # label files give (area-weighted majority of the faces)
    train = [LabeledMesh(m.mesh, m.face_labels, m.part_names) for m in meshes[:2]]
    seg = VertexSegmenter(train_size=300, random_state=7).fit(train)
    predicted = seg.predict(target.mesh)
    np.testing.assert_array_equal(got, vertex_to_face_labels(target, predicted))
    # the accuracy printed is the per-vertex accuracy of that prediction
    truth = face_to_vertex_labels(target, target.face_labels)
    vertex_acc = float(np.mean(predicted == truth))
    m = re.search(r"accuracy against 2_labels.txt: ([0-9.]+)% of vertices, ([0-9.]+)% of faces", out)
    assert m and abs(float(m.group(1)) - 100 * vertex_acc) < 0.051
    assert abs(float(m.group(2)) - 100 * np.mean(got == target.face_labels)) < 0.051
    assert vertex_acc > 0.5
    data = png.read_bytes()
    assert data[:8] == PNG_MAGIC
    width, height = struct.unpack(">II", data[16:24])  # IHDR
    assert 0.8 * width < height < 1.5 * width  # with --truth: true beside predicted, a row for each side
    assert str(out_labels) in out and str(png) in out


def test_segment_gz_output(capsys, labelled_humanoids, tmp_path):
    import gzip

    root, meshes = labelled_humanoids
    out_labels = tmp_path / "pred_labels.txt.gz"
    code, _, err = run(capsys, "segment", "--train", root / "0.off", "--predict", root / "2.off",
                       "-o", out_labels, "--train-size", 100)
    assert code == 0, err
    text = gzip.decompress(out_labels.read_bytes()).decode()
    assert text.splitlines()[0] in meshes[0].part_names


@pytest.mark.parametrize("option, method, size", [("--sample", "sample", 300), ("--decimate", "decimate", 0.4)])
def test_segment_big_mesh_routes_match_library(capsys, labelled_humanoids, tmp_path, option, method, size):
    from geodesic_tda.datasets import LabeledMesh, read_face_labels, vertex_to_face_labels
    from geodesic_tda.segmentation import VertexSegmenter
    from geodesic_tda.transfer import predict_large

    root, meshes = labelled_humanoids
    out_labels = tmp_path / "pred.txt"
    code, out, err = run(capsys, "segment", "--train", root / "0.off", "--train", root / "1.off",
                         "--predict", root / "2.off", "-o", out_labels, "--train-size", 200, "--seed", 3,
                         option, size)
    assert code == 0, err
    assert "labels transferred" in out
    target = meshes[2]
    got, _ = read_face_labels(out_labels, target.n_faces, target.part_names)
    train = [LabeledMesh(m.mesh, m.face_labels, m.part_names) for m in meshes[:2]]
    seg = VertexSegmenter(train_size=200, random_state=3).fit(train)
    expected = predict_large(seg, target.mesh, method=method, size=size, random_state=3)
    np.testing.assert_array_equal(got, vertex_to_face_labels(target, expected))


def test_segment_big_mesh_bad_arguments(capsys, labelled_humanoids, tmp_path):
    root, _ = labelled_humanoids
    base = ["segment", "--train", root / "0.off", "--predict", root / "2.off", "-o", tmp_path / "o.txt"]
    assert_usage_error(capsys, base + ["--sample", "0"], "argument --sample: must be a vertex count >= 1 (an integer "
                                                         "such as 500) or a fraction in (0, 1]")
    assert_usage_error(capsys, base + ["--decimate", "1.5"], "argument --decimate: must be a vertex count >= 1")
    assert_usage_error(capsys, base + ["--sample", "300.0"], "argument --sample: must be a vertex count >= 1")
    assert_usage_error(capsys, base + ["--sample", "10", "--decimate", "10"], "not allowed with argument")
    assert_usage_error(capsys, base + ["--transfer", "nearest"], "--transfer needs --sample N or --decimate N")
    assert_usage_error(capsys, base + ["--sample", "10", "--transfer", "map"], "--transfer map is the decimation")
    assert not (tmp_path / "o.txt").exists()


def test_segment_bad_arguments(capsys, labelled_humanoids, tmp_path):
    root, _ = labelled_humanoids
    lonely = write_off(tmp_path / "lonely.off", make_humanoid(1000, seed=9, return_labels=False))
    out = tmp_path / "o.txt"
    assert_usage_error(capsys, ["segment", "--predict", root / "2.off", "-o", out],
                       "one of the arguments --train --model is required")
    assert_usage_error(capsys, ["segment", "--train", ":x", "--predict", root / "2.off", "-o", out],
                       "argument --train: must be MESH:LABELS")
    assert_usage_error(capsys, ["segment", "--train", lonely, "--predict", root / "2.off", "-o", out],
                       "no labels given and no lonely_labels.txt[.gz] next to it")
    assert_usage_error(capsys, ["segment", "--train", f"{root / '0.off'}:{tmp_path / 'none.txt'}",
                                "--predict", root / "2.off", "-o", out], "labels file not found")
    assert_usage_error(capsys, ["segment", "--train", root / "0.off", "--predict", tmp_path / "none.off",
                                "-o", out], "mesh file not found")
    # a label file for another mesh: the faces do not match
    assert_usage_error(capsys, ["segment", "--train", f"{lonely}:{root / '0_labels.txt'}",
                                "--predict", root / "2.off", "-o", out], "0_labels.txt")
    assert not out.exists()


def test_segment_sample_one_point_zero_is_every_vertex(capsys, labelled_humanoids, tmp_path):
    """``--sample 1.0`` is the fraction 1.0 (every vertex, as the help says), not one vertex."""
    from geodesic_tda.datasets import LabeledMesh, read_face_labels, vertex_to_face_labels
    from geodesic_tda.segmentation import VertexSegmenter

    root, meshes = labelled_humanoids
    out_labels = tmp_path / "pred.txt"
    code, out, err = run(capsys, "segment", "--train", root / "0.off", "--predict", root / "2.off",
                         "-o", out_labels, "--train-size", 150, "--seed", 3, "--sample", "1.0")
    assert code == 0, err
    assert "--sample 1.0 covers every vertex: the whole mesh signed, nothing transferred" in out
    target = meshes[2]
    got, _ = read_face_labels(out_labels, target.n_faces, target.part_names)
    seg = VertexSegmenter(train_size=150, random_state=3).fit([LabeledMesh(meshes[0].mesh, meshes[0].face_labels,
                                                                           meshes[0].part_names)])
    np.testing.assert_array_equal(got, vertex_to_face_labels(target, seg.predict(target.mesh)))


def test_segment_checks_every_input_before_training(capsys, labelled_humanoids, tmp_path, no_training):
    root, _ = labelled_humanoids
    out = tmp_path / "o.txt"
    base = ["segment", "--train", root / "0.off", "--predict", root / "2.off", "-o", out]
    # the true labels of another mesh: the face count does not match
    assert_usage_error(capsys, base + ["--truth", root / "0_labels.txt"], "0_labels.txt")
    assert_usage_error(capsys, base + ["--png", tmp_path / "parts.xyz"], "--png file: cannot write")
    assert_usage_error(capsys, base + ["--decimate", "3"], "--decimate 3 keeps 3 of the")
    assert_usage_error(capsys, base + ["--distance-profile", "99999999999999999999999"],
                       "argument --distance-profile: must be an integer from 0 to 1000")
    assert_usage_error(capsys, base + ["--threads", "1099511627776"], "argument --threads: must be an integer from 1")
    big_index = tmp_path / "big_index.off"
    big_index.write_text(f"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 {2**64}\n")
    assert_usage_error(capsys, ["segment", "--train", root / "0.off", "--predict", big_index, "-o", out],
                       "big_index.off")
    assert not out.exists() and not (tmp_path / "parts.xyz").exists()


def test_segment_quiet_prints_the_scores_only(capsys, labelled_humanoids, tmp_path, terminal):
    root, _ = labelled_humanoids
    base = ["segment", "--train", root / "0.off", "--predict", root / "2.off", "--truth", root / "2_labels.txt",
            "--train-size", 100]
    code, out, err = run(capsys, *base, "-o", tmp_path / "a.txt", "-q")
    assert code == 0, err
    assert err == ""
    line, rand_index = out.splitlines()  # the two results: the accuracies, the Rand Index error
    assert line.startswith("accuracy against 2_labels.txt: ")
    assert rand_index.startswith("Rand Index error (the segmentation benchmark's, face-based): ")
    # without -q, on a terminal: the account of the work, and a bar for each long step: the
    # meshes signed for training counted, the classifier's fit by its name and time, the
    # prediction's two steps counted
    code, out, err = run(capsys, *base, "-o", tmp_path / "b.txt")
    assert code == 0, err
    assert "read 1 training mesh" in out and "trained on" in out and "written" in out
    assert line in out and rand_index in out
    assert re.search(r"reading: .*0/2", err)
    assert re.search(r"signing training meshes: .*0/1", err)
    assert "fitting the classifier: " in err
    assert re.search(r"predicting 2.off: .*0/2", err)
    assert (tmp_path / "a.txt").read_text() == (tmp_path / "b.txt").read_text()



# -- segment --model: a model from geodesic-tda train ---------------------------------------------
def read_vertex_labels(path):
    import gzip

    data = path.read_bytes()
    if path.name.endswith(".gz"):
        data = gzip.decompress(data)
    return data.decode().splitlines()


def test_segment_model_equals_segment_train(capsys, labelled_humanoids, trained_model, tmp_path):
    from geodesic_tda.datasets import read_face_labels, vertex_to_face_labels

    root, meshes = labelled_humanoids
    target = meshes[2]
    by_model, by_training = tmp_path / "model.txt", tmp_path / "train.txt"
    vertices = tmp_path / "vertices.txt.gz"
    code, out, err = run(capsys, "segment", "--model", trained_model, "--predict", root / "2.off",
                         "-o", by_model, "--vertex-labels", vertices, "--threads", "1")
    assert code == 0, err
    assert f"read the model {trained_model} (8 parts: head, torso" in out
    code, _, err = run(capsys, "segment", "--train", root / "0.off", "--train", root / "1.off", *MODEL_OPTIONS,
                       "--predict", root / "2.off", "-o", by_training)
    assert code == 0, err
    assert by_model.read_bytes() == by_training.read_bytes()
    # the per-vertex file: a part name per vertex, in vertex order, which gives the face file
    names = read_vertex_labels(vertices)
    assert len(names) == target.n_vertices
    assert set(names) <= set(target.part_names)
    index = np.array([target.part_names.index(n) for n in names])
    got, _ = read_face_labels(by_model, target.n_faces, target.part_names)
    np.testing.assert_array_equal(got, vertex_to_face_labels(target, index))
    assert np.mean(index == target.vertex_labels) > 0.5


@pytest.mark.parametrize("option, method, size", [("--sample", "sample", 300), ("--decimate", "decimate", 0.4)])
def test_segment_model_with_truth_png_and_big_mesh_routes(capsys, labelled_humanoids, trained_model, tmp_path,
                                                          option, method, size):
    from geodesic_tda import load_segmenter
    from geodesic_tda.datasets import read_face_labels, vertex_to_face_labels
    from geodesic_tda.transfer import predict_large

    root, meshes = labelled_humanoids
    target = meshes[2]
    out_labels, png, vertices = tmp_path / "pred.txt", tmp_path / "pred.png", tmp_path / "v.txt"
    code, out, err = run(capsys, "segment", "--model", trained_model, "--predict", root / "2.off", "-o", out_labels,
                         "--truth", root / "2_labels.txt", "--png", png, "--vertex-labels", vertices,
                         "--seed", 5, option, size)
    assert code == 0, err
    assert "labels transferred" in out and "accuracy against 2_labels.txt" in out
    expected = predict_large(load_segmenter(trained_model), target.mesh, method=method, size=size, random_state=5)
    got, _ = read_face_labels(out_labels, target.n_faces, target.part_names)
    np.testing.assert_array_equal(got, vertex_to_face_labels(target, expected))
    assert read_vertex_labels(vertices) == [target.part_names[i] for i in expected]
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_segment_png_without_truth_shows_both_sides(capsys, labelled_humanoids, trained_model, tmp_path):
    # no truth: the predicted parts, and beside them the same seen from the other side
    from matplotlib.image import imread

    root, _ = labelled_humanoids
    png = tmp_path / "alone.png"
    code, out, err = run(capsys, "segment", "--model", trained_model, "--predict", root / "2.off",
                         "-o", tmp_path / "o.txt", "--png", png)
    assert code == 0, err
    assert png.read_bytes()[:8] == PNG_MAGIC
    img = imread(png)[..., :3]
    assert img.shape[1] > 1.5 * img.shape[0]  # two panels side by side
    drawn = (img < 0.95).any(axis=2)  # not the white background
    half = img.shape[1] // 2
    assert drawn[:, :half].mean() > 0.02 and drawn[:, half:].mean() > 0.02

def test_segment_model_saved_without_part_names(capsys, labelled_humanoids, tmp_path):
    # a model saved from the library without part_names_: labels are written as class numbers
    from conftest import fast_segmenter

    root, meshes = labelled_humanoids
    seg = fast_segmenter(train_size=100).fit([meshes[0].mesh], [meshes[0].vertex_labels])  # no names
    assert not hasattr(seg, "part_names_")
    model = seg.save(tmp_path / "plain.model")
    vertices = tmp_path / "v.txt"
    code, out, err = run(capsys, "segment", "--model", model, "--predict", root / "2.off", "-o", tmp_path / "o.txt",
                         "--vertex-labels", vertices)
    assert code == 0, err
    assert read_vertex_labels(vertices) == [str(i) for i in seg.predict(meshes[2].mesh)]
    # part names that do not fit the classes, or that a PSB label file cannot hold
    base = ["segment", "--predict", root / "2.off", "-o", tmp_path / "bad.txt"]
    seg.part_names_ = ("head",)
    assert_usage_error(capsys, base + ["--model", seg.save(tmp_path / "few.model")],
                       "few.model' has classes [0, 1, 2, 3, 4, 5, 6, 7] but 1 part names")
    seg.part_names_ = ("upper arm",) + meshes[0].part_names[1:]
    assert_usage_error(capsys, base + ["--model", seg.save(tmp_path / "spaces.model")],
                       "spaces.model' has bad part names: part_names must be non-empty strings without spaces")
    assert not (tmp_path / "bad.txt").exists()


def test_segment_bad_model_file_is_one_line(capsys, labelled_humanoids, trained_model, tmp_path):
    import json

    root, _ = labelled_humanoids
    out, vertices, png = tmp_path / "o.txt", tmp_path / "v.txt", tmp_path / "p.png"

    def refused(model, match):
        assert_usage_error(capsys, ["segment", "--model", model, "--predict", root / "2.off", "-o", out,
                                    "--vertex-labels", vertices, "--png", png], match)

    refused(tmp_path / "none.model", "model file not found: ")
    refused(root / "0_labels.txt", "model file '" + str(root / "0_labels.txt") + "' is not a geodesic-tda model")
    npz = tmp_path / "arrays.npz"
    np.savez(npz, a=np.arange(4))
    refused(npz, "(a zip or numpy .npz archive)")
    data = trained_model.read_bytes()
    cut = tmp_path / "cut.model"
    cut.write_bytes(data[: len(data) // 2])
    refused(cut, "is truncated or has bytes added")
    # a model from another version of geodesic-tda: the header rewritten, the pickle kept
    magic, head, rest = data.split(b"\n", 2)
    header = json.loads(head)
    header["versions"]["geodesic_tda"] = "0.0.1"
    old = tmp_path / "old.model"
    old.write_bytes(magic + b"\n" + json.dumps(header).encode() + b"\n" + rest)
    refused(old, "was saved by geodesic-tda 0.0.1, this is ")
    from geodesic_tda.segmentation.persist import FORMAT_VERSION

    header["format_version"] = FORMAT_VERSION + 1  # a newer format than this version reads
    old.write_bytes(magic + b"\n" + json.dumps(header).encode() + b"\n" + rest)
    refused(old, f"is a model of format version {FORMAT_VERSION + 1}")
    assert not out.exists() and not vertices.exists() and not png.exists()


def test_segment_model_checks_every_input_first(capsys, labelled_humanoids, trained_model, tmp_path, no_training):
    root, _ = labelled_humanoids
    out = tmp_path / "o.txt"
    base = ["segment", "--model", trained_model, "--predict", root / "2.off", "-o", out]
    # the model file comes first: a bad one is named even when other inputs are missing too
    text = tmp_path / "not_a_model.txt"
    text.write_text("hello\n")
    assert_usage_error(capsys, ["segment", "--model", text, "--predict", tmp_path / "none.off", "-o", out],
                       "not_a_model.txt' is not a geodesic-tda model")
    assert_usage_error(capsys, base + ["--train-size", "100"], "--train-size: training option of the segmenter, "
                                                               "fixed in --model")
    assert_usage_error(capsys, base + ["--no-face-vote", "--crease", "1"],
                       "--crease, --no-face-vote: training options of the segmenter")
    assert_usage_error(capsys, base + ["--train", root / "0.off"], "argument --train: not allowed with argument --model")
    assert_usage_error(capsys, base + ["--truth", root / "0_labels.txt"], "0_labels.txt")
    assert_usage_error(capsys, base + ["--vertex-labels", tmp_path / "no" / "v.txt"],
                       "cannot write --vertex-labels file")
    assert_usage_error(capsys, base + ["--png", tmp_path / "parts.xyz"], "--png file: cannot write")
    assert_usage_error(capsys, base + ["--decimate", "3"], "--decimate 3 keeps 3 of the")
    assert_usage_error(capsys, ["segment", "--model", trained_model, "--predict", tmp_path / "none.off", "-o", out],
                       "mesh file not found")
    assert not out.exists()


def test_segment_never_overwrites_an_input(capsys, labelled_humanoids, trained_model, tmp_path, no_training):
    root, _ = labelled_humanoids
    before = {p: p.read_bytes() for p in (root / "2.off", root / "0_labels.txt", trained_model)}
    base = ["segment", "--model", trained_model, "--predict", root / "2.off"]
    assert_usage_error(capsys, base + ["-o", root / "2.off"], "output file '" + str(root / "2.off") + "' is the "
                                                             "--predict mesh")
    assert_usage_error(capsys, base + ["-o", trained_model], "is the --model file")
    assert_usage_error(capsys, base + ["-o", tmp_path / "o.txt", "--truth", root / "2_labels.txt",
                                       "--vertex-labels", root / "2_labels.txt"], "is the --truth file")
    assert_usage_error(capsys, base + ["-o", tmp_path / "o.txt", "--vertex-labels", tmp_path / "o.txt"],
                       "--vertex-labels file '" + str(tmp_path / "o.txt") + "' is also the output file")
    assert_usage_error(capsys, ["segment", "--train", root / "0.off", "--predict", root / "2.off",
                                "-o", root / "0_labels.txt"], "is the --train labels file")
    assert all(p.read_bytes() == data for p, data in before.items())
    assert not (tmp_path / "o.txt").exists()


def test_segment_model_quiet_and_bars(capsys, labelled_humanoids, trained_model, tmp_path, terminal):
    root, _ = labelled_humanoids
    base = ["segment", "--model", trained_model, "--predict", root / "2.off", "--truth", root / "2_labels.txt"]
    code, out, err = run(capsys, *base, "-o", tmp_path / "a.txt", "-q")
    assert code == 0, err
    assert err == ""
    line, rand_index = out.splitlines()
    assert line.startswith("accuracy against 2_labels.txt: ") and rand_index.startswith("Rand Index error")
    code, out, err = run(capsys, *base, "-o", tmp_path / "b.txt")
    assert code == 0, err
    assert "read the model" in out and "trained on" not in out
    assert re.search(r"predicting 2.off: .*0/2", err) and "signing training meshes" not in err
    assert (tmp_path / "a.txt").read_bytes() == (tmp_path / "b.txt").read_bytes()


def test_segment_html_page_and_rand_index(capsys, labelled_humanoids, trained_model, tmp_path):
    import json

    from geodesic_tda.datasets import read_face_labels
    from geodesic_tda.evaluate import rand_index_error

    root, meshes = labelled_humanoids
    target = meshes[2]
    page, labels = tmp_path / "2.html", tmp_path / "2.txt"
    code, out, err = run(capsys, "segment", "--model", trained_model, "--predict", root / "2.off", "-o", labels,
                         "--truth", root / "2_labels.txt", "--html", page)
    assert code == 0, err
    text = page.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and str(page) in out
    assert "<script src=" not in text.lower().replace(" ", "")  # plotly is embedded, nothing fetched
    for name in target.part_names:
        assert json.dumps(name) in text or f">{name}<" in text  # the legend
    # the Rand Index error printed is the metric's, of the written labels against the truth
    predicted, _ = read_face_labels(labels, target.n_faces, target.part_names)
    m = re.search(r"Rand Index error \(the segmentation benchmark's, face-based\): ([0-9.]+)%", out)
    assert m and abs(float(m.group(1)) - 100 * rand_index_error(target, target.face_labels, predicted)) < 0.006


def test_segment_html_without_plotly_fails_before_work(capsys, labelled_humanoids, trained_model, tmp_path,
                                                        monkeypatch, no_training):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "plotly" else real(name, *a))
    root, _ = labelled_humanoids
    out = tmp_path / "2.txt"
    code, _, err = run(capsys, "segment", "--model", trained_model, "--predict", root / "2.off", "-o", out,
                       "--html", tmp_path / "2.html")
    assert code == 2 and 'pip install "geodesic-tda[html]"' in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
