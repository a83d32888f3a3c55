"""``geodesic-tda diagrams``, run in-process: the saved diagrams equal the engine's; every bad
argument is one line."""

from __future__ import annotations

import numpy as np
import pytest
from cli_helpers import assert_usage_error, run, write_off

import geodesic_tda as gt


def test_diagrams_all_vertices_equals_engine(capsys, octa_off, tmp_path):
    out_path = tmp_path / "out.npz"
    code, out, err = run(capsys, "diagrams", octa_off, "-o", out_path)
    assert code == 0, err
    loaded = gt.DiagramSet.load(out_path)
    expected = gt.MeshGraph(gt.load_mesh(octa_off)).diagrams()
    assert loaded == expected
    assert loaded.metadata["essential"] == "inf"
    assert "6 vertices, 12 edges" in out
    assert f"6 basepoints: {expected.n_pairs} pairs" in out
    assert str(out_path) in out


def test_diagrams_options_equal_engine(capsys, humanoid_off, humanoid, tmp_path):
    out_path = tmp_path / "h.npz"
    code, _, err = run(capsys, "diagrams", humanoid_off, "--basepoints", "3,0-4,700", "--essential", "drop",
                       "--min-persistence", "0.01", "--threads", "2", "--quiet", "-o", out_path)
    assert code == 0, err
    expected = gt.MeshGraph(humanoid).diagrams([3, 0, 1, 2, 3, 4, 700], essential="drop", min_persistence=0.01)
    got = gt.DiagramSet.load(out_path)
    assert got == expected
    assert got.metadata["min_persistence"] == 0.01
    assert not np.isinf(got.pairs).any()


def test_diagrams_many_chunks_equal_one_call(capsys, humanoid_off, humanoid, tmp_path):
    """All vertices of a 1200-vertex mesh go through several chunks of iter_diagrams."""
    out_path = tmp_path / "all.npz"
    code, _, err = run(capsys, "diagrams", humanoid_off, "--essential", "finite", "-o", out_path)
    assert code == 0, err
    assert gt.DiagramSet.load(out_path) == gt.MeshGraph(humanoid).diagrams(essential="finite")


def test_diagrams_random_basepoints(capsys, humanoid_off, tmp_path):
    a, b, c = (tmp_path / f"{x}.npz" for x in "abc")
    for path, seed in ((a, 1), (b, 1), (c, 2)):
        code, _, err = run(capsys, "diagrams", humanoid_off, "--n-basepoints", 25, "--seed", seed, "-o", path)
        assert code == 0, err
    da, db, dc = (gt.DiagramSet.load(p) for p in (a, b, c))
    assert da == db
    assert not np.array_equal(da.basepoints, dc.basepoints)
    bp = da.basepoints
    assert bp.size == 25 and np.unique(bp).size == 25 and np.all(np.diff(bp) > 0)


def test_diagrams_several_components_warns_on_one_line(capsys, tmp_path):
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 0, 0], [6, 0, 0], [5, 1, 0]]
    path = write_off(tmp_path / "two.off", gt.Mesh(v, [[0, 1, 2], [3, 4, 5]]))
    code, out, err = run(capsys, "diagrams", path, "-o", tmp_path / "two.npz")
    assert code == 0
    assert "2 components" in out
    assert err.count("\n") == 1 and "warning: the mesh has 2 connected components" in err


@pytest.mark.parametrize(
    "extra, match",
    [
        (["--basepoints", "1,x"], "argument --basepoints: must be comma-separated vertex indices such as 0,17,42"),
        (["--basepoints", ""], "must be comma-separated vertex indices"),
        (["--basepoints", "-3"], "must be comma-separated vertex indices"),
        (["--basepoints", "5-2"], "range '5-2' is empty"),
        (["--basepoints", "0,6"], "--basepoints: vertex 6 is out of range: octa.off has 6 vertices (valid indices are 0..5)"),
        (["--essential", "forever"], "argument --essential: invalid choice: 'forever'"),
        (["--min-persistence", "-1"], "argument --min-persistence: must be a finite number >= 0"),
        (["--min-persistence", "abc"], "must be a number >= 0, got 'abc'"),
        (["--threads", "0"], "argument --threads: must be an integer from 1 to 1024 (or -1 for all cores)"),
        (["--n-basepoints", "7"], "--n-basepoints 7 is more than the 6 vertices of octa.off"),
        (["--n-basepoints", "0"], "argument --n-basepoints: must be an integer >= 1"),
        (["--n-basepoints", "2", "--basepoints", "1"], "give --basepoints or --n-basepoints, not both"),
    ],
)
def test_diagrams_bad_arguments(capsys, octa_off, tmp_path, extra, match):
    out_path = tmp_path / "never.npz"
    assert_usage_error(capsys, ["diagrams", octa_off, *extra, "-o", out_path], match)
    assert not out_path.exists()


def test_diagrams_bad_files(capsys, octa_off, tmp_path):
    assert_usage_error(capsys, ["diagrams", tmp_path / "missing.off", "-o", tmp_path / "x.npz"],
                       "mesh file not found")
    assert_usage_error(capsys, ["diagrams", octa_off, "-o", tmp_path / "nodir" / "x.npz"],
                       "directory")
    assert_usage_error(capsys, ["diagrams", octa_off, "-o", tmp_path], "is a directory")
    assert_usage_error(capsys, ["diagrams", octa_off], "the following arguments are required: -o/--output")
    bad = tmp_path / "bad.off"
    bad.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n")  # truncated
    line = assert_usage_error(capsys, ["diagrams", bad, "-o", tmp_path / "x.npz"], "bad.off")
    assert "cannot" in line or "truncated" in line or "expected" in line
    faces_out = tmp_path / "faces.off"
    faces_out.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n")
    assert_usage_error(capsys, ["diagrams", faces_out, "-o", tmp_path / "x.npz"], "vertex 9")


@pytest.mark.parametrize(
    "extra, match",
    [
        (["--basepoints", "99999999999999999999999"], "--basepoints: vertex 99999999999999999999999 is out of range"),
        (["--basepoints", str(2**64 - 1)], f"--basepoints: vertex {2**64 - 1} is out of range"),
        (["--basepoints", str(2**63)], f"--basepoints: vertex {2**63} is out of range"),
        (["--n-basepoints", "99999999999999999999999"], "--n-basepoints 99999999999999999999999 is more than the 6"),
        (["--threads", "1099511627776"], "argument --threads: must be an integer from 1 to 1024 (or -1 for all cores)"),
    ],
)
def test_diagrams_huge_integers_are_one_clear_line(capsys, octa_off, tmp_path, extra, match):
    out_path = tmp_path / "never.npz"
    line = assert_usage_error(capsys, ["diagrams", octa_off, *extra, "-o", out_path], match)
    assert "incompatible function arguments" not in line and "OverflowError" not in line
    assert not out_path.exists()


def test_diagrams_range_checked_before_it_is_expanded(capsys, octa_off, tmp_path, monkeypatch):
    from geodesic_tda.cli import common

    def never(self):
        raise AssertionError("the range was expanded before it was checked")

    monkeypatch.setattr(common.IndexList, "indices", never)
    assert_usage_error(capsys, ["diagrams", octa_off, "--basepoints", "0-50000000", "-o", tmp_path / "x.npz"],
                       "--basepoints: vertex 6 is out of range: octa.off has 6 vertices")


def test_diagrams_face_index_too_large_for_64_bits(capsys, tmp_path):
    for index in (2**64, 2**64 - 1, 2**63):
        path = tmp_path / "big_index.off"
        path.write_text(f"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 {index}\n")
        line = assert_usage_error(capsys, ["diagrams", path, "-o", tmp_path / "x.npz"], "big_index.off")
        assert "Overflow" not in line and ("too large" in line or "out of range" in line or "vertex" in line)


def test_diagrams_summary_before_computing_and_quiet(capsys, octa_off, tmp_path, monkeypatch, terminal):
    seen = []
    original = gt.MeshGraph.iter_diagrams

    def spy(self, *args, **kwargs):
        seen.append(capsys.readouterr().out)  # what was printed before any diagram
        yield from original(self, *args, **kwargs)

    monkeypatch.setattr(gt.MeshGraph, "iter_diagrams", spy)
    code, out, err = run(capsys, "diagrams", octa_off, "-o", tmp_path / "a.npz")
    assert code == 0, err
    assert "octa.off: 6 vertices, 12 edges, 1 component" in seen[0]
    assert "6 basepoints" in out and "written" in out
    code, out, err = run(capsys, "diagrams", octa_off, "-q", "-o", tmp_path / "b.npz")
    assert code == 0 and out == "" and err == ""
    assert gt.DiagramSet.load(tmp_path / "b.npz") == gt.DiagramSet.load(tmp_path / "a.npz")


def test_diagrams_bar_on_a_terminal(capsys, octa_off, tmp_path, terminal):
    code, _, err = run(capsys, "diagrams", octa_off, "-o", tmp_path / "a.npz")
    assert code == 0 and "diagrams" in err and "basepoint" in err
