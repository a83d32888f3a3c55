"""``geodesic-tda demo``: the pictures are written, the accuracy printed; bad arguments."""

from __future__ import annotations

import re

from cli_helpers import PNG_MAGIC, assert_usage_error, run


def test_demo_writes_pictures(capsys, tmp_path):
    code, out, err = run(capsys, "demo", "--n-vertices", 1000, "--n-train", 1, "--out-dir", tmp_path,
                         "--seed", 1, "--quiet")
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


def test_demo_bad_arguments(capsys, tmp_path):
    (tmp_path / "a_file").write_text("not a directory")
    assert_usage_error(capsys, ["demo", "--out-dir", tmp_path / "a_file"], "is not a directory")
    assert_usage_error(capsys, ["demo", "--n-vertices", "10"], "--n-vertices must be between 1000 and 200000")
    assert_usage_error(capsys, ["demo", "--n-vertices", "many"], "argument --n-vertices: must be an integer >= 1")
