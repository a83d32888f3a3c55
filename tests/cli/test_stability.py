"""``geodesic-tda stability``: the experiments run and draw; bad arguments."""

from __future__ import annotations

from cli_helpers import PNG_MAGIC, assert_usage_error, run
from strategies import bumpy_sphere

from geodesic_tda.cli.stability import experiments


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
