"""``geodesic-tda segment``: the labels written equal the library's prediction; every bad
argument is one line."""

from __future__ import annotations

import re
import struct

import numpy as np
import pytest
from cli_helpers import PNG_MAGIC, assert_usage_error, run, write_off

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
    assert width > 1.5 * height  # with --truth: the true parts beside the predicted ones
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
    assert_usage_error(capsys, base + ["--sample", "0"], "argument --sample: must be a vertex count >= 1 or a fraction")
    assert_usage_error(capsys, base + ["--decimate", "1.5"], "argument --decimate: must be a vertex count >= 1")
    assert_usage_error(capsys, base + ["--sample", "10", "--decimate", "10"], "not allowed with argument")
    assert_usage_error(capsys, base + ["--transfer", "nearest"], "--transfer needs --sample N or --decimate N")
    assert_usage_error(capsys, base + ["--sample", "10", "--transfer", "map"], "--transfer map is the decimation")
    assert not (tmp_path / "o.txt").exists()


def test_segment_bad_arguments(capsys, labelled_humanoids, tmp_path):
    root, _ = labelled_humanoids
    lonely = write_off(tmp_path / "lonely.off", make_humanoid(1000, seed=9, return_labels=False))
    out = tmp_path / "o.txt"
    assert_usage_error(capsys, ["segment", "--predict", root / "2.off", "-o", out],
                       "the following arguments are required: --train")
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
