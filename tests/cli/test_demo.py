"""``geodesic-tda demo``: the pictures are written, the accuracy printed; bad arguments."""

from __future__ import annotations

import re

from cli_helpers import PNG_MAGIC, assert_usage_error, run


def test_demo_writes_pictures(capsys, tmp_path, terminal):
    code, out, err = run(capsys, "demo", "--n-vertices", 1000, "--n-train", 1, "--out-dir", tmp_path,
                         "--seed", 1)
    assert code == 0, err
    pngs = sorted(tmp_path.glob("*.png"))
    names = {p.name for p in pngs}
    assert names == {"demo_segmentation.png", "demo_distance.png", "demo_diagram.png"}
    for p in pngs:
        data = p.read_bytes()
        assert data[:8] == PNG_MAGIC and len(data) > 5000
        assert str(p) in out  # every file name is printed
    assert "signatures" in out and "done in" in out
    accuracy = float(re.search(r"per-vertex accuracy ([0-9.]+)%", out).group(1))
    assert 30.0 < accuracy <= 100.0  # 8 parts: far above chance even with one small training mesh
    assert not list(tmp_path.glob("*.tmp"))
    # on a terminal, a bar for every step longer than a moment: the segmenter has no progress
    # hook yet, so training and prediction show the step's name and its time
    for step in ("building humanoids", "signatures", "training", "predicting", "pictures"):
        assert step in err, step


def test_demo_quiet_makes_the_folder_at_the_end(capsys, tmp_path, terminal):
    out_dir = tmp_path / "new" / "a" / "b"
    code, out, err = run(capsys, "demo", "--n-vertices", 1000, "--n-train", 1, "--out-dir", out_dir,
                         "--seed", 1, "-q")
    assert code == 0, err
    assert err == ""  # no bar under -q, even on a terminal
    (line,) = out.splitlines()  # only the result
    assert "per-vertex accuracy" in line
    assert sorted(p.name for p in out_dir.iterdir()) == ["demo_diagram.png", "demo_distance.png",
                                                         "demo_segmentation.png"]


def test_demo_bad_arguments(capsys, tmp_path):
    (tmp_path / "a_file").write_text("not a directory")
    assert_usage_error(capsys, ["demo", "--out-dir", tmp_path / "a_file"], "is not a directory")
    assert_usage_error(capsys, ["demo", "--n-vertices", "10"], "--n-vertices must be between 1000 and 200000")
    assert_usage_error(capsys, ["demo", "--n-vertices", "many"], "argument --n-vertices: must be an integer >= 1")
    assert_usage_error(capsys, ["demo", "--n-train", "99999999999999999999999"],
                       "argument --n-train: must be an integer from 1 to 100")
    # a failed check creates no folder
    assert_usage_error(capsys, ["demo", "--n-vertices", "10", "--out-dir", tmp_path / "new" / "a" / "b"],
                       "--n-vertices must be between 1000 and 200000")
    assert not (tmp_path / "new").exists()
    assert_usage_error(capsys, ["demo", "--out-dir", tmp_path / "a_file" / "sub"], "is not a writable directory")
