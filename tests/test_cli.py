"""The command line, run in-process through ``main([...])`` (and once as the installed script)."""

from __future__ import annotations

import re
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

import geodesic_tda as gt
from geodesic_tda.cli import main
from geodesic_tda.datasets import make_humanoid

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def write_off(path: Path, mesh) -> Path:
    """Write a mesh as OFF by hand (file order kept)."""
    m = gt.as_mesh(mesh)
    lines = ["OFF", f"{m.n_vertices} {m.n_faces} 0"]
    lines += [" ".join(repr(float(x)) for x in v) for v in m.vertices]
    lines += ["3 " + " ".join(str(int(i)) for i in f) for f in m.faces]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture
def octa_off(tmp_path):
    v = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
    f = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]]
    return write_off(tmp_path / "octa.off", gt.Mesh(np.array(v, float) * [1.0, 1.3, 0.7], f))


@pytest.fixture(scope="module")
def humanoid():
    return make_humanoid(n_vertices=1200, seed=2)


@pytest.fixture
def humanoid_off(tmp_path, humanoid):
    return write_off(tmp_path / "human.off", humanoid)


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_usage_error(capsys, argv, match):
    code, out, err = run(capsys, *argv)
    assert code == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err  # one line, no traceback
    assert "Traceback" not in err
    assert lines[0].startswith("geodesic-tda")
    assert ": error: " in lines[0]
    assert match in lines[0], lines[0]
    return lines[0]


# -- diagrams -------------------------------------------------------------------------------------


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
        (["--threads", "0"], "argument --threads: must be an integer >= 1 (or -1 for all cores)"),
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


def test_no_command_and_unknown_command(capsys, octa_off, tmp_path):
    code, out, _ = run(capsys)
    assert code == 2 and "diagrams" in out and "demo" in out
    assert_usage_error(capsys, ["frobnicate"], "invalid choice: 'frobnicate'")
    assert_usage_error(capsys, ["diagrams", octa_off, "-o", tmp_path / "x.npz", "--bogus"],
                       "unrecognized arguments: --bogus")


def test_help_exits_zero(capsys):
    code, out, _ = run(capsys, "diagrams", "--help")
    assert code == 0 and "--n-basepoints" in out


def test_version(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0
    assert out.strip() == f"geodesic-tda {gt.__version__}"


def test_installed_console_script():
    exe = shutil.which("geodesic-tda")
    if exe is None:
        pytest.skip("the geodesic-tda console script is not on PATH (package not installed)")
    res = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == f"geodesic-tda {gt.__version__}"
    res = subprocess.run([exe, "diagrams", "no_such_file.off", "-o", "x.npz"], capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 2
    assert res.stderr.strip() == "geodesic-tda diagrams: error: mesh file not found: 'no_such_file.off'"


def test_module_entry_point():
    res = subprocess.run([sys.executable, "-m", "geodesic_tda.cli", "--version"], capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().startswith("geodesic-tda ")


# -- demo -----------------------------------------------------------------------------------------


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


# -- mmd, stability -------------------------------------------------------------------------------


@pytest.fixture
def spheres(tmp_path):
    a = write_off(tmp_path / "a.off", trimesh.creation.icosphere(subdivisions=2))
    b = write_off(tmp_path / "b.off", trimesh.creation.icosphere(subdivisions=2, radius=1.0))
    return a, b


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


def test_stability_runs_and_draws(capsys, spheres, tmp_path):
    a, _ = spheres
    png = tmp_path / "stab.png"
    code, out, err = run(capsys, "stability", a, "--pairs", 10, "--png", png)
    assert code == 0, err
    assert "a.off" in out
    assert png.read_bytes()[:8] == PNG_MAGIC
    assert_usage_error(capsys, ["stability", a, "--png", tmp_path / "nodir" / "s.png"], "does not exist")


# -- segment --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def labelled_humanoids(tmp_path_factory):
    from geodesic_tda.datasets import make_humanoid_dataset, write_face_labels

    root = tmp_path_factory.mktemp("humanoids")
    meshes = make_humanoid_dataset(3, n_vertices=1000, seed=4)
    for m in meshes:
        write_off(root / f"{m.id}.off", m)
        write_face_labels(root / f"{m.id}_labels.txt", m.face_labels, m.part_names)
    return root, meshes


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


# -- evaluate -------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def psb_root(labelled_humanoids, tmp_path_factory):
    """A Labeled PSB layout (root/Toy/<id>.off + <id>_labels.txt) of three small humanoids."""
    src, meshes = labelled_humanoids
    root = tmp_path_factory.mktemp("psb")
    (root / "Toy").mkdir()
    for m in meshes:
        for name in (f"{m.id}.off", f"{m.id}_labels.txt"):
            shutil.copy(src / name, root / "Toy" / name)
    return root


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
