"""``geodesic-tda train``: the model written is the library's segmenter fitted on the same
meshes with the same options, with the part names; every bad argument is one line and
writes nothing; the staged training and prediction of the command line equal ``fit`` and
``predict``. (``train`` then ``segment --model`` equals ``segment --train``: test_segment.py.)"""

from __future__ import annotations

import argparse
import re

import numpy as np
from cli_helpers import assert_usage_error, run

from geodesic_tda import load_segmenter
from geodesic_tda.datasets import LabeledMesh
from geodesic_tda.segmentation import VertexSegmenter


def library_training(meshes):
    """The training meshes as the command line reads them: labels from the face files."""
    return [LabeledMesh(m.mesh, m.face_labels, m.part_names) for m in meshes]


def test_train_writes_the_library_segmenter(labelled_humanoids, trained_model):
    _, meshes = labelled_humanoids
    seg = load_segmenter(trained_model)
    assert seg.part_names_ == meshes[0].part_names  # the humanoid's part order, the PSB names
    params = seg.get_params(deep=False)
    assert (params["train_size"], params["random_state"], params["n_jobs"]) == (200, 3, 1)
    reference = VertexSegmenter(train_size=200, random_state=3, n_jobs=1).fit(library_training(meshes[:2]))
    np.testing.assert_array_equal(seg.classes_, reference.classes_)
    for a, b in zip(seg.train_vertices_, reference.train_vertices_):
        np.testing.assert_array_equal(a, b)
    # fitted through the stages, predicting as fit() then predict() (one thread: bit-exact)
    target = meshes[2].mesh
    assert np.array_equal(seg.predict_proba(target), reference.predict_proba(target))


def test_train_options_reach_the_segmenter(capsys, labelled_humanoids, tmp_path):
    root, meshes = labelled_humanoids
    model = tmp_path / "m.model"
    code, out, err = run(capsys, "train", "--train", f"{root / '1.off'}:{root / '1_labels.txt'}", "-o", model,
                         "--train-size", 80, "--no-face-vote", "--no-assign-regions", "--crease", 1.5,
                         "--branch-layout", 0, "--distance-profile", 5, "--no-local-shape", "--seed", 11)
    assert code == 0, err
    assert re.search(r"read 1 training mesh \(\d+ vertices, parts: head, torso", out)
    assert "trained on 80 vertices" in out
    assert f"written {model} (" in out and f"geodesic-tda segment --model {model} --predict MESH" in out
    p = load_segmenter(model).get_params(deep=False)
    assert (p["train_size"], p["face_vote"], p["assign_regions"], p["smoothing_crease"], p["branch_layout"],
            p["distance_profile"], p["local_shape"], p["random_state"]) == (80, False, False, 1.5, 0.0, 5, False, 11)


def test_train_metric_split_and_size_options(capsys, labelled_humanoids, tmp_path):
    root, _ = labelled_humanoids
    model = tmp_path / "m.model"
    code, out, err = run(capsys, "train", "--train", root / "1.off", "-o", model, "--train-size", 60, "-q",
                         "--metric", "fmm", "--no-split-regions", "--split-margin", 0.7, "--max-vertices", 600,
                         "--no-merge-exclusive", "--no-patch-vote", "--patch-angle", 35, "--signature-budget", 500,
                         "--no-keep-apart", "--no-mesh-frame", "--harmonize-names", "--orient-training", "auto",
                         "--no-coverage")
    assert code == 0, err
    p = load_segmenter(model).get_params(deep=False)
    assert (p["metric"], p["split_regions"], p["split_margin"], p["max_vertices"], p["merge_exclusive"],
            p["patch_vote"], p["patch_angle"], p["signature_budget"], p["keep_apart"], p["mesh_frame"],
            p["harmonize_names"], p["orient_training"], p["coverage"]) == (
        "fmm", False, 0.7, 600, False, False, 35.0, 500, False, False, True, "auto", False)
    code, out, err = run(capsys, "train", "--train", root / "1.off", "-o", model, "--train-size", 60, "-q",
                         "--signature-budget", "all", "--orient-training", "always")
    assert code == 0, err
    p = load_segmenter(model).get_params(deep=False)
    assert p["signature_budget"] is None and p["orient_training"] is True
    default = VertexSegmenter().get_params(deep=False)
    code, out, err = run(capsys, "train", "--train", root / "1.off", "-o", model, "--train-size", 60, "-q")
    assert code == 0, err
    p = load_segmenter(model).get_params(deep=False)
    for name in ("metric", "split_regions", "split_margin", "max_vertices", "merge_exclusive", "patch_vote",
                 "patch_angle", "signature_budget", "keep_apart", "mesh_frame", "harmonize_names",
                 "orient_training", "coverage"):
        assert p[name] == default[name], name
    good = ["train", "--train", root / "1.off", "-o", model]
    assert_usage_error(capsys, [*good, "--split-margin", "0"], "argument --split-margin: must be a number in (0, 1]")
    assert_usage_error(capsys, [*good, "--split-margin", "1.5"], "argument --split-margin")
    assert_usage_error(capsys, [*good, "--metric", "exact"], "argument --metric: invalid choice")
    assert_usage_error(capsys, [*good, "--orient-training", "yes"], "argument --orient-training: invalid choice")
    assert_usage_error(capsys, [*good, "--max-vertices", "3"], "argument --max-vertices")
    assert_usage_error(capsys, [*good, "--signature-budget", "0"],
                       "argument --signature-budget: must be an integer >= 1 or 'all', got '0'")
    assert_usage_error(capsys, [*good, "--patch-angle", "180"],
                       "argument --patch-angle: must be an angle in degrees in [0, 180), got '180'")


def test_train_bad_arguments_write_nothing(capsys, labelled_humanoids, tmp_path, no_training):
    root, _ = labelled_humanoids
    model = tmp_path / "m.model"
    good = ["--train", root / "0.off"]
    assert_usage_error(capsys, ["train", "-o", model], "the following arguments are required: --train")
    assert_usage_error(capsys, ["train", *good], "the following arguments are required: -o/--output")
    assert_usage_error(capsys, ["train", *good, "--train", tmp_path / "none.off", "-o", model], "mesh file not found")
    assert_usage_error(capsys, ["train", *good, "--train", f"{root / '1.off'}:{tmp_path / 'none.txt'}", "-o", model],
                       "labels file not found")
    assert_usage_error(capsys, ["train", *good, "-o", tmp_path / "no" / "m.model"],
                       "cannot write output file '" + str(tmp_path / "no" / "m.model") + "': directory")
    assert_usage_error(capsys, ["train", *good, "-o", tmp_path], "is a directory: give a file name")
    assert_usage_error(capsys, ["train", *good, "-o", root / "0_labels.txt"],
                       "is the --train labels file")
    assert_usage_error(capsys, ["train", *good, "--train-size", "0", "-o", model], "argument --train-size")
    assert_usage_error(capsys, ["train", *good, "--threads", "0", "-o", model], "argument --threads")
    assert not model.exists()
    assert (root / "0_labels.txt").read_text().startswith("head")


def test_train_bad_label_file_is_one_line(capsys, labelled_humanoids, tmp_path):
    root, _ = labelled_humanoids
    model = tmp_path / "m.model"
    # labels of another mesh: the face count does not match (found while reading, before training)
    assert_usage_error(capsys, ["train", "--train", f"{root / '0.off'}:{root / '1_labels.txt'}", "-o", model],
                       "1_labels.txt")
    assert not model.exists()


def test_train_bars_and_quiet(capsys, labelled_humanoids, tmp_path, terminal):
    root, _ = labelled_humanoids
    base = ["train", "--train", root / "0.off", "--train", root / "1.off", "--train-size", 60, "--threads", 1]
    code, out, err = run(capsys, *base, "-o", tmp_path / "a.model", "-q")
    assert code == 0, err
    assert out == "" and err == ""
    code, out, err = run(capsys, *base, "-o", tmp_path / "b.model")
    assert code == 0, err
    # a bar counting the training meshes signed (named as they go), then the classifier's fit
    assert re.search(r"signing training meshes: .*0/2", err)
    assert "0.off" in err and "1.off" in err
    assert "fitting the classifier: " in err
    assert "written" in out
    assert (tmp_path / "a.model").read_bytes() == (tmp_path / "b.model").read_bytes()


def test_staged_fit_and_predict_equal_fit_and_predict(labelled_humanoids):
    """The command line's fit (prepare each mesh, then fit_prepared) and predict (prepare,
    then predict_proba_prepared) are the library's fit and predict, label for label."""
    from conftest import fast_segmenter

    from geodesic_tda.cli import segmenter as staged

    _, meshes = labelled_humanoids
    args = argparse.Namespace(quiet=True)
    train, target = library_training(meshes[:2]), meshes[2].mesh
    for options in ({}, {"neighbourhood": ()}):
        ours = staged.fit(args, fast_segmenter(random_state=4, **options), train, ["a", "b"])
        theirs = fast_segmenter(random_state=4, **options).fit(train)
        for a, b in zip(ours.train_vertices_, theirs.train_vertices_):
            np.testing.assert_array_equal(a, b)
        pred = staged.predict(args, ours, target)
        if options:
            # without averages, fit signs only the sampled vertices: their per-vertex columns
            # come from batches of another size, which BLAS may round apart in the last bit
            # (a tree's split can move): the library's route that signs whole meshes is the
            # same numbers, fit's agrees on all but a few vertices
            whole = fast_segmenter(random_state=4, **options).fit_prepared(
                [theirs.prepare(m) for m in train], [m.vertex_labels for m in train])
            np.testing.assert_array_equal(pred, whole.predict(target))
            assert np.mean(pred == theirs.predict(target)) > 0.99
        else:  # fit signs every vertex itself: the same numbers
            np.testing.assert_array_equal(pred, theirs.predict(target))


def test_train_says_what_harmonize_names_renamed(capsys, labelled_humanoids, tmp_path):
    # two copies of the training meshes call the upper arm "arm": each is cross-predicted by
    # meshes most of which call it "upperarm", so both are trained as "upperarm" and train says so
    import shutil

    root, meshes = labelled_humanoids
    for i in (1, 2):
        shutil.copy(root / f"{i}.off", tmp_path / f"{i}r.off")
        text = (root / f"{i}_labels.txt").read_text().splitlines()
        (tmp_path / f"{i}r_labels.txt").write_text("\n".join("arm" if line == "upperarm" else line for line in text)
                                                   + "\n")
    model = tmp_path / "m.model"
    files = [root / "0.off", root / "1.off", root / "0.off", tmp_path / "2r.off", tmp_path / "1r.off"]
    code, out, err = run(capsys, "train", *[x for f in files for x in ("--train", f)], "-o", model,
                         "--train-size", 200, "--harmonize-names", "--seed", 1, "--threads", 1)
    assert code == 0, err
    said = out + err
    assert "trained 2r.off's arm as upperarm" in said and "trained 1r.off's arm as upperarm" in said
    seg = load_segmenter(model)
    assert "arm" not in [seg.part_names_[c] for c in seg.classes_]
    # without the option nothing is renamed and nothing is said
    code, out, err = run(capsys, "train", *[x for f in files for x in ("--train", f)], "-o", model,
                         "--train-size", 200, "--seed", 1, "--threads", 1)
    assert code == 0, err
    assert "trained 2r.off's" not in out + err
    assert "arm" in [load_segmenter(model).part_names_[c] for c in load_segmenter(model).classes_]


def test_train_says_how_it_oriented_the_training_meshes(capsys, labelled_humanoids, tmp_path):
    root, _ = labelled_humanoids
    model = tmp_path / "m.model"
    files = [x for i in (0, 1, 2) for x in ("--train", root / f"{i}.off")]
    code, out, err = run(capsys, "train", *files, "-o", model, "--train-size", 150, "--seed", 1, "--threads", 1,
                         "--orient-training", "always")
    assert code == 0, err
    said = out + err
    assert "turned into one orientation: 0.off " in said and " deg, 2.off " in said
    seg = load_segmenter(model)
    assert seg.training_rotations_.shape == (3, 3, 3)
    code, out, err = run(capsys, "train", *files, "-o", model, "--train-size", 150, "--seed", 1, "--threads", 1,
                         "--orient-training", "auto")
    assert code == 0, err
    scores = load_segmenter(model).orientation_scores_
    assert f"{100 * scores[0]:.1f}% right with the others as given, {100 * scores[1]:.1f}% turned" in out + err
    code, out, err = run(capsys, "train", *files, "-o", model, "--train-size", 150, "--seed", 1, "--threads", 1,
                         "--orient-training", "off")
    assert code == 0, err
    assert "orientation" not in out + err and "--orient-training" not in out + err
    assert load_segmenter(model).get_params()["orient_training"] is False
