"""``geodesic-tda mmd``: the test runs and reports; bad arguments."""

from __future__ import annotations

import re

import pytest
import trimesh
from cli_helpers import assert_usage_error, run

from geodesic_tda.cli.mmd import compare_files


def test_mmd_runs(capsys, spheres):
    a, b = spheres
    code, out, err = run(capsys, "mmd", a, b, "--basepoints", 20, "--permutations", 99, "--seed", 3)
    assert code == 0, err
    assert "p-value" in out and "a.off" in out and "b.off" in out
    assert "99 permutations" in out


def test_mmd_bad_arguments(capsys, spheres, tmp_path):
    a, _ = spheres
    assert_usage_error(capsys, ["mmd", a, tmp_path / "none.off"], "mesh file not found")
    (tmp_path / "zipped.off.gz").write_bytes(b"")  # named in the error, not read
    assert_usage_error(capsys, ["mmd", a, tmp_path / "zipped.off"], "zipped.off.gz' exists: pass that name")
    assert_usage_error(capsys, ["mmd", a, a, "--alpha", "2"], "argument --alpha: must be a number in (0, 1)")
    assert_usage_error(capsys, ["mmd", a, a, "--basepoints", "100000"], "n_basepoints must be at most")


def test_compare_files_equals_compare_meshes():
    """The command's library call (formerly ``stats.run_mmd_cli``) is ``compare_meshes`` plus
    the report text."""
    from geodesic_tda import stats

    sphere = trimesh.creation.icosphere(subdivisions=2)
    box = trimesh.creation.box(extents=(4.0, 1.0, 1.0))
    box = box.subdivide().subdivide().subdivide()
    diff = stats.compare_meshes(sphere, box, n_basepoints=30, n_permutations=199, seed=1)
    result, text = compare_files(sphere, box, basepoints=30, permutations=199, seed=1)
    assert result.p_value == diff.p_value and "different" in text and "1/sqrt(surface area)" in text
    with pytest.raises(ValueError, match="alpha must be in"):
        compare_files(sphere, box, alpha=2.0)


def test_mmd_overflowing_mesh_is_one_clear_line(capsys, tmp_path):
    """Coordinates of 1e155: edge lengths and areas overflow. Refused in one line that names the
    mesh (once mesh validation checks the coordinate range, its message comes first)."""
    s = trimesh.creation.icosphere(subdivisions=2)
    huge = tmp_path / "huge.off"  # by hand: gt.Mesh itself refuses such coordinates
    huge.write_text("\n".join(["OFF", f"{len(s.vertices)} {len(s.faces)} 0"]
                              + [" ".join(repr(float(x) * 1e155) for x in v) for v in s.vertices]
                              + ["3 " + " ".join(str(int(i)) for i in f) for f in s.faces]) + "\n")
    line = assert_usage_error(capsys, ["mmd", huge, huge, "--basepoints", 10, "--permutations", 9], "huge")
    assert "NaN" not in line


def test_mmd_bounds_and_quiet(capsys, spheres, terminal):
    a, b = spheres
    assert_usage_error(capsys, ["mmd", a, b, "--permutations", "99999999999999999999999"],
                       "argument --permutations: must be an integer from 1 to 10000000")
    code, out, err = run(capsys, "mmd", a, b, "--basepoints", 20, "--permutations", 99, "-q")
    assert code == 0 and err == ""
    assert out.startswith("MMD two-sample test: a.off")
    assert out.splitlines()[-1] == "  (diagrams scaled by 1/sqrt(surface area))"  # no time under -q
    code, loud, err = run(capsys, "mmd", a, b, "--basepoints", 20, "--permutations", 99)
    assert code == 0 and "diagram families and permutations" in err
    assert loud.startswith(out) and re.fullmatch(r"  \([0-9.]+ m?s\)", loud.splitlines()[-1])  # and the time

