"""``geodesic-tda evaluate``: the protocols give the library's scores; bad arguments."""

from __future__ import annotations

import re

import pytest
from cli_helpers import assert_usage_error, run


@pytest.mark.parametrize("profile, regions, shape", [(0, False, True), (4, True, False)])
def test_evaluate_loo_matches_library(capsys, psb_root, tmp_path, profile, regions, shape):
    import json

    from geodesic_tda.datasets import load_labeled_psb
    from geodesic_tda.evaluate import leave_one_mesh_out
    from geodesic_tda.segmentation import VertexSegmenter

    out_json = tmp_path / "loo.json"
    code, out, err = run(capsys, "evaluate", "--root", psb_root, "--category", "Toy", "--protocol", "loo",
                         "--ids", "0-1", "--train-size", 200, "--seed", 1, "--confusion", "--json", out_json,
                         "--distance-profile", profile, *([] if regions else ["--no-assign-regions"]),
                         *([] if shape else ["--no-local-shape", "--no-global-frame", "--no-assign-branches",
                                             "--no-face-vote", "--branch-layout", "0.5", "--no-area-profile",
                                             "--crease", "0"]))
    assert code == 0, err
    expected = leave_one_mesh_out(load_labeled_psb(psb_root, "Toy", ids=[0, 1]),
                                  VertexSegmenter(train_size=200, random_state=1, distance_profile=profile,
                                                  assign_regions=regions, local_shape=shape,
                                                  global_frame=shape, assign_branches=shape,
                                                  face_vote=shape, branch_layout=0.2 if shape else 0.5,
                                                  profile_weights="area" if shape else None,
                                                  smoothing_crease=3.0 if shape else 0.0))
    mean = float(re.search(r"^\s+mean\s+([0-9.]+)", out, flags=re.M).group(1))
    assert abs(mean - expected.mean) < 5e-4
    assert "confusion (rows: true part" in out
    saved = json.loads(out_json.read_text())
    assert saved["protocol"] == "leave-one-mesh-out"
    assert abs(saved["mean_vertex_accuracy"] - expected.mean) < 1e-12


def test_evaluate_within_and_across(capsys, psb_root):
    code, out, err = run(capsys, "evaluate", "--root", psb_root, "--category", "toy", "--protocol", "within",
                         "--ids", "0-1", "--train-fraction", 0.2)
    assert code == 0, err
    assert "within-mesh" in out and "ids 0, 1" in out
    code, out, err = run(capsys, "evaluate", "--root", psb_root, "--category", "Toy", "--protocol", "across",
                         "--test-ids", 2, "--train-size", 150)
    assert code == 0, err
    assert "across-meshes" in out
    assert re.search(r"^\s+2\s+\d+", out, flags=re.M)  # mesh 2 is the one tested


def test_evaluate_bad_arguments(capsys, psb_root, tmp_path):
    base = ["evaluate", "--root", psb_root]
    assert_usage_error(capsys, ["evaluate", "--root", tmp_path / "none", "--category", "Toy"], "is not a directory")
    assert_usage_error(capsys, [*base, "--category", "Dragon"], "category 'Dragon' not found")
    assert_usage_error(capsys, [*base, "--category", "Toy", "--ids", "7"], "has no mesh with id 7")
    assert_usage_error(capsys, [*base, "--category", "Toy", "--ids", "a-b"], "must be comma-separated mesh ids")
    assert_usage_error(capsys, [*base, "--category", "Toy", "--protocol", "across"], "needs --test-ids")
    assert_usage_error(capsys, [*base, "--category", "Toy", "--protocol", "kfold"], "invalid choice: 'kfold'")
    assert_usage_error(capsys, [*base, "--category", "Toy", "--train-fraction", "0.1"],
                       "--train-fraction is only for --protocol within")
    assert_usage_error(capsys, [*base, "--category", "Toy", "--ids", "1", "--protocol", "loo"],
                       "needs at least 2 meshes")


def test_evaluate_quiet_prints_the_table_only(capsys, psb_root, terminal):
    args = ["evaluate", "--root", psb_root, "--category", "Toy", "--protocol", "within", "--ids", "0-1",
            "--train-fraction", 0.2]
    code, loud, err = run(capsys, *args)
    assert code == 0, err
    assert "reading" in err and "protocol within" in err  # bars: the protocols have no progress hook
    code, out, err = run(capsys, *args, "-q")
    assert code == 0 and err == ""
    assert "within-mesh" in out and "read 2 Toy meshes" not in out and "read 2 Toy meshes" in loud
    mean = [line for line in out.splitlines() if line.strip().startswith("mean")]
    assert len(mean) == 1 and mean[0] in loud  # the same scores (the table's times may differ)

