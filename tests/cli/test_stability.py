"""``geodesic-tda stability``: the experiments run and draw; bad arguments."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from cli_helpers import PNG_MAGIC, assert_usage_error, run, write_off
from scipy.sparse.csgraph import connected_components
from strategies import bumpy_sphere

import geodesic_tda as gt
from geodesic_tda.cli.stability import experiments, largest_component


def test_stability_runs_and_draws(capsys, spheres, tmp_path):
    a, _ = spheres
    png = tmp_path / "stab.png"
    code, out, err = run(capsys, "stability", a, "--pairs", 10, "--png", png)
    assert code == 0, err
    assert "a.off" in out
    assert png.read_bytes()[:8] == PNG_MAGIC
    assert_usage_error(capsys, ["stability", a, "--png", tmp_path / "nodir" / "s.png"], "does not exist")


def test_experiments_library_call(tmp_path):
    m = bumpy_sphere()
    out, text = experiments(m, n_pairs=30, seed=0, figure=tmp_path / "s.png")
    assert set(out) == {"neighbours", "distances", "noise"}
    assert all(v["n_violations"] == 0 for v in out.values())
    assert out["neighbours"]["n_pairs"] == 30 and "mesh-edge neighbours" in text
    assert (tmp_path / "s.png").is_file()
    again, _ = experiments(m, n_pairs=30, seed=0)
    assert again == out


def test_stability_pair_count_is_bounded(capsys, spheres):
    a, _ = spheres
    assert_usage_error(capsys, ["stability", a, "--pairs", "99999999999999999999999"],
                       "argument --pairs: must be an integer from 1 to 100000")


def _two_pieces(tmp_path):
    """A sphere (162 vertices) and, far away, a lone triangle."""
    s = trimesh.creation.icosphere(subdivisions=2)
    v = np.vstack([[[5.0, 0, 0], [6.0, 0, 0], [5.0, 1, 0]], s.vertices])  # the triangle first
    f = np.vstack([[[0, 1, 2]], np.asarray(s.faces) + 3])
    return gt.Mesh(v, f)


def test_largest_component_against_scipy(tmp_path):
    m = _two_pieces(tmp_path)
    with pytest.warns(gt.SeveralComponentsWarning):
        graph = gt.MeshGraph(m)
    whole, sub, original = largest_component(m)
    assert whole.n_components == 2 == graph.n_components
    # reference: scipy's components of the edge graph
    A = graph.to_scipy()
    _, comp = connected_components(A, directed=False)
    big = np.argmax(np.bincount(comp))
    np.testing.assert_array_equal(original, np.flatnonzero(comp == big))
    np.testing.assert_array_equal(sub.vertices, m.vertices[original])
    np.testing.assert_array_equal(original[sub.faces], m.faces[1:])  # the sphere's faces, renumbered
    assert gt.MeshGraph(sub).n_components == 1
    connected = gt.Mesh(m.vertices[3:], m.faces[1:] - 3)
    _, same, none = largest_component(connected)
    assert same is connected and none is None


def test_stability_several_components_and_tiny_meshes_print_no_nan(capsys, tmp_path):
    two = write_off(tmp_path / "two.off", _two_pieces(tmp_path))
    code, out, err = run(capsys, "stability", two, "--pairs", 20, "--png", tmp_path / "two.png")
    assert code == 0, err
    assert "nan" not in out.lower() and "warning" not in err
    assert "2 connected components: the experiments run on the largest (162 vertices, 480 edges" in out
    assert (tmp_path / "two.png").read_bytes()[:8] == PNG_MAGIC
    # two lone triangles: every pair "at a distance up to a quarter of the largest" is a vertex
    # with itself (bound 0): said in words, not as NaN statistics
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 0, 0], [6, 0, 0], [5, 1, 0]]
    tiny = write_off(tmp_path / "tiny.off", gt.Mesh(v, [[0, 1, 2], [3, 4, 5]]))
    code, out, err = run(capsys, "stability", tiny)
    assert code == 0, err
    assert "nan" not in out.lower()
    assert "d_B / bound: undefined, no pair has a positive bound" in out


def test_stability_quiet_and_bars(capsys, spheres, tmp_path, terminal):
    a, _ = spheres
    code, out, err = run(capsys, "stability", a, "--pairs", 10, "-q", "--png", tmp_path / "s.png")
    assert code == 0 and err == ""
    assert out.startswith("a.off: 162 vertices") and "figure written" not in out
    assert not [line for line in out.splitlines() if line.startswith("(")]  # no time
    code, loud, err = run(capsys, "stability", a, "--pairs", 10, "--png", tmp_path / "s.png")
    assert code == 0 and "stability" in err  # the bar over the experiments
    assert loud.startswith(out) and "figure written to" in loud

