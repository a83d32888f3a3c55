"""Labeled PSB reader, label conversions and procedural humanoids."""

from __future__ import annotations

import gzip
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import PSB_ROOT
from scipy import sparse
from scipy.sparse.csgraph import connected_components

from geodesic_tda import Mesh
from geodesic_tda.datasets import (
    HUMAN_PARTS,
    HUMANOID_POSES,
    LabeledMesh,
    face_to_vertex_labels,
    load_labeled_mesh,
    load_labeled_psb,
    make_humanoid,
    make_humanoid_dataset,
    read_face_labels,
    vertex_to_face_labels,
    write_face_labels,
)

PSB = PSB_ROOT

needs_psb = pytest.mark.skipif(
    not (PSB / "Human").is_dir(),
    reason=f"Labeled PSB data not found at {PSB} (see ../shared/data/labeled_psb/README.md)",
)

# ----------------------------------------------------------------------------- helpers

# a unit square split into 2 triangles, then a strip of 4 triangles: 6 vertices... keep it tiny
OFF_4 = """OFF
5 4 0
0 0 0
1 0 0
1 1 0
0 1 0
0.5 0.5 1
3 0 1 4
3 1 2 4
3 2 3 4
3 3 0 4
"""


def _write(path: Path, text: str, compress: bool = False) -> Path:
    if compress:
        path = path.with_name(path.name + ".gz")
        path.write_bytes(gzip.compress(text.encode()))
    else:
        path.write_text(text)
    return path


def _toy_root(tmp_path: Path, labels: str, compress: bool = False, mesh_id: int = 3) -> Path:
    d = tmp_path / "Toy"
    d.mkdir(exist_ok=True)
    _write(d / f"{mesh_id}.off", OFF_4, compress)
    _write(d / f"{mesh_id}_labels.txt", labels, compress)
    return tmp_path


def _edge_components(faces: np.ndarray, n: int) -> int:
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    g = sparse.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))
    return connected_components(g, directed=False)[0]


def _brute_face_to_vertex(vertices, faces, labels, n_labels):
    v, f = np.asarray(vertices, float), np.asarray(faces)
    out = []
    for x in range(len(v)):
        total = [0.0] * n_labels
        count = [0] * n_labels
        biggest = [0.0] * n_labels
        for j, face in enumerate(f):
            if x in face and labels[j] >= 0:
                a, b, c = v[face]
                area = 0.5 * np.linalg.norm(np.cross(b - a, c - a))
                total[labels[j]] += area
                count[labels[j]] += 1
                biggest[labels[j]] = max(biggest[labels[j]], area)
        if sum(count) == 0:
            out.append(-1)
            continue
        if max(total) <= 0:
            total, biggest = [float(c) for c in count], [0.0] * n_labels
        best = max(total)
        tied = [lab for lab in range(n_labels) if total[lab] > 0 and total[lab] >= best * (1 - 1e-9)]
        top = max(biggest[lab] for lab in tied)
        out.append(min(lab for lab in tied if biggest[lab] == top))
    return np.array(out)


def _brute_vertex_to_face(vertices, faces, vlabels):
    v = np.asarray(vertices, float)
    out = []
    for face in np.asarray(faces):
        labs = [int(vlabels[i]) for i in face]
        angles = []
        for i in range(3):
            p, q, r = v[face[i]], v[face[(i + 1) % 3]], v[face[(i + 2) % 3]]
            u, w = q - p, r - p
            angles.append(np.arctan2(np.linalg.norm(np.cross(u, w)), u @ w))
        votes = [labs.count(lab) if lab >= 0 else 0 for lab in labs]
        if max(votes) == 0:
            out.append(-1)
            continue
        best = max(votes)
        cands = [i for i in range(3) if votes[i] == best]
        winner = max(cands, key=lambda i: (angles[i], -i))
        out.append(labs[winner])
    return np.array(out)


def _grid_mesh(nx=6, ny=5, jitter=0.0, seed=0):
    rng = np.random.default_rng(seed)
    xs, ys = np.meshgrid(np.arange(nx, dtype=float), np.arange(ny, dtype=float), indexing="ij")
    v = np.stack([xs.ravel(), ys.ravel(), np.zeros(nx * ny)], axis=1)
    v[:, :2] += jitter * rng.uniform(-1, 1, size=(nx * ny, 2))
    f = []
    for i in range(nx - 1):
        for j in range(ny - 1):
            a, b, c, d = i * ny + j, (i + 1) * ny + j, (i + 1) * ny + j + 1, i * ny + j + 1
            f += [[a, b, c], [a, c, d]]
    return v, np.array(f)


# ----------------------------------------------------------------------------- Labeled PSB data


@needs_psb
def test_psb_human_loads_with_readme_part_names():
    meshes = load_labeled_psb(PSB, "Human")
    assert [m.id for m in meshes] == list(range(1, 11))
    assert meshes[0].n_vertices == 4706 and meshes[0].n_faces == 9408  # Human/1.off header
    for m in meshes:
        assert m.category == "Human"
        assert m.part_names == HUMAN_PARTS
        assert m.face_labels.shape == (m.n_faces,) and m.face_labels.min() >= 0
        assert set(m.face_labels.tolist()) == set(range(8))  # every Human mesh has all 8 parts
        assert m.vertex_labels.shape == (m.n_vertices,) and m.vertex_labels.min() >= 0
        assert 1343 <= m.n_vertices <= 16_500


@needs_psb
def test_psb_every_face_labelled_once_matches_raw_file():
    [m] = load_labeled_psb(PSB, "ant", ids=[85])  # case-insensitive category
    assert m.category == "Ant"
    lines = gzip.decompress((PSB / "Ant" / "85_labels.txt.gz").read_bytes()).decode().splitlines()
    seen = np.zeros(m.n_faces, int)
    for name, idx in zip(lines[::2], lines[1::2]):
        faces = np.array(idx.split(), dtype=int) - 1
        seen[faces] += 1
        assert np.all(m.face_labels[faces] == m.part_names.index(name.strip()))
    assert np.all(seen == 1)


@needs_psb
def test_psb_shared_part_order_and_ids_subset():
    a = load_labeled_psb(PSB, "Airplane", ids=[62, 61])
    assert [m.id for m in a] == [61, 62]
    assert a[0].part_names == a[1].part_names == ("body", "wing", "stabilizer", "rudder", "engine")
    assert 4 not in a[0].face_labels  # 61 has no engine, label 4 still means engine
    [one] = load_labeled_psb(PSB, "Hand", ids=181)
    assert one.id == 181


@needs_psb
def test_psb_gz_and_plain_give_the_same_mesh(tmp_path):
    d = tmp_path / "Human"
    d.mkdir()
    for name in ("9.off.gz", "9_labels.txt.gz"):
        (d / name[:-3]).write_bytes(gzip.decompress((PSB / "Human" / name).read_bytes()))
    shutil.copy(PSB / "Human" / "1.off.gz", d)
    shutil.copy(PSB / "Human" / "1_labels.txt.gz", d)
    [plain] = load_labeled_psb(tmp_path, "Human", ids=[9])
    [packed] = load_labeled_psb(PSB, "Human", ids=[9])
    np.testing.assert_array_equal(plain.vertices, packed.vertices)
    np.testing.assert_array_equal(plain.faces, packed.faces)
    np.testing.assert_array_equal(plain.face_labels, packed.face_labels)
    assert [m.id for m in load_labeled_psb(tmp_path, "Human")] == [1, 9]


# ----------------------------------------------------------------------------- reader, synthetic


@pytest.mark.parametrize("compress", [False, True])
def test_reads_plain_and_gz(tmp_path, compress):
    root = _toy_root(tmp_path, "roof\n1 2 \nwall\n3 4\n", compress)
    [m] = load_labeled_psb(root, "Toy")
    assert m.part_names == ("roof", "wall")  # unknown category: sorted names
    assert m.face_labels.tolist() == [0, 0, 1, 1]
    assert m.id == 3 and m.n_vertices == 5 and m.n_faces == 4
    assert isinstance(m.mesh, Mesh)


def test_unknown_category_names_sorted_and_user_order(tmp_path):
    root = _toy_root(tmp_path, "zeta\n1 2\nalpha\n3 4\n")
    [m] = load_labeled_psb(root, "Toy")
    assert m.part_names == ("alpha", "zeta") and m.face_labels.tolist() == [1, 1, 0, 0]
    [m] = load_labeled_psb(root, "Toy", part_names=("zeta", "alpha", "other"))
    assert m.face_labels.tolist() == [0, 0, 1, 1]
    with pytest.raises(ValueError, match="part 'zeta', which is not in part_names"):
        load_labeled_psb(root, "Toy", part_names=("alpha",))


def test_read_face_labels_first_appearance_and_merge(tmp_path):
    p = _write(tmp_path / "x_labels.txt", "b\n4\na\n1 2\nb\n3\n")
    labels, names = read_face_labels(p, 4)
    assert names == ("b", "a") and labels.tolist() == [1, 1, 0, 0]


@pytest.mark.parametrize(
    "text, match",
    [
        ("roof\n1 2\nwall\n3\n", r"leaves 1 of 4 faces without a label \(first: face 4"),
        ("roof\n1 2 3\nwall\n3 4 2\n", r"assigns 2 of 4 faces more than once \(first: face 2.*'roof', 'wall'"),
        ("roof\n1 1 2 3 4\n", r"assigns 1 of 4 faces more than once \(first: face 1, 1-based, listed 2 times"),
        ("roof\n1 2 5\nwall\n3 4\n", r"refers to face 5 \(part 'roof'\) but the mesh has 4 faces"),
        ("roof\n0 1 2\nwall\n3 4\n", r"refers to face 0 .*indices are 1-based"),
        ("roof\n1 2 x3\nwall\n3 4\n", r"line 2 \(faces of part 'roof'\): 'x3' is not an integer"),
        ("roof\n1 2.0\nwall\n3 4\n", r"'2.0' is not an integer"),
        ("roof\n1 2\nwall\n", r"odd number of lines \(3\)"),
        ("roof\n1 2\n3 4\n", r"odd number of lines \(3\)"),
        ("1 2\nroof\n3 4\nwall\n", r"line 1: expected a part name \(one word\), got '1 2'"),
        ("7\n1 2 3 4\n", r"line 1: expected a part name, got the number '7'"),
        ("", r"is empty"),
    ],
)
def test_bad_label_files(tmp_path, text, match):
    root = _toy_root(tmp_path, text)
    with pytest.raises(ValueError, match=match) as info:
        load_labeled_psb(root, "Toy")
    if text:
        assert "3_labels.txt" in str(info.value)  # names the file
    with pytest.raises(ValueError, match=match):
        read_face_labels(root / "Toy" / "3_labels.txt", 4)


def test_big_label_file_message_counts(tmp_path):
    n = 16000
    idx = list(range(1, n + 1)) + list(range(12, 27))  # 15 faces twice, first face 12
    p = _write(tmp_path / "big_labels.txt", "a\n" + " ".join(map(str, idx)) + "\n")
    with pytest.raises(ValueError, match=r"big_labels.txt' assigns 15 of 16000 faces more than once \(first: face 12"):
        read_face_labels(p, n)


def test_missing_root_category_id_labels(tmp_path):
    with pytest.raises(FileNotFoundError, match="root directory not found"):
        load_labeled_psb(tmp_path / "nope", "Human")
    root = _toy_root(tmp_path, "roof\n1 2 3 4\n")
    (root / "Other").mkdir()
    with pytest.raises(ValueError, match="category 'Human' not found .*categories there: Other, Toy"):
        load_labeled_psb(root, "Human")
    with pytest.raises(ValueError, match=r"no mesh with id 4, 9 .*ids there: 3"):
        load_labeled_psb(root, "Toy", ids=[3, 4, 9])
    with pytest.raises(ValueError, match="no <id>.off"):
        load_labeled_psb(root, "Other")
    with pytest.raises(TypeError, match="ids must be integers"):
        load_labeled_psb(root, "Toy", ids=["3"])
    with pytest.raises(TypeError, match="ids must be an int or an iterable"):
        load_labeled_psb(root, "Toy", ids="3")
    with pytest.raises(ValueError, match="ids is empty"):
        load_labeled_psb(root, "Toy", ids=[])
    with pytest.raises(TypeError, match="category must be a string"):
        load_labeled_psb(root, 3)
    _write(root / "Toy" / "5.off", OFF_4)
    with pytest.raises(FileNotFoundError, match=r"has no label file: expected .*5_labels.txt"):
        load_labeled_psb(root, "Toy")
    with pytest.raises(FileNotFoundError, match="labels file not found"):
        read_face_labels(root / "Toy" / "5_labels.txt", 4)


def test_write_read_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    labels = rng.integers(0, 3, size=50)
    labels[:3] = [0, 1, 2]
    names = ("a", "b", "c")
    for name in ("out_labels.txt", "out_labels.txt.gz"):
        p = write_face_labels(tmp_path / name, labels, names)
        back, back_names = read_face_labels(p, 50, part_names=names)
        np.testing.assert_array_equal(back, labels)
        assert back_names == names
    assert gzip.decompress((tmp_path / "out_labels.txt.gz").read_bytes()).startswith(b"a\n")
    with pytest.raises(ValueError, match="face_labels must be < 3"):
        write_face_labels(tmp_path / "bad.txt", [0, 3], names)
    with pytest.raises(ValueError, match="non-empty 1-D"):
        write_face_labels(tmp_path / "bad.txt", [[0]], names)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        write_face_labels(tmp_path / "nodir" / "x.txt", [0], names)
    assert not (tmp_path / "bad.txt").exists()


def test_load_labeled_mesh(tmp_path):
    mp = _write(tmp_path / "m.off", OFF_4, compress=True)
    lp = _write(tmp_path / "m_labels.txt", "roof\n1 2\nwall\n3 4\n")
    m = load_labeled_mesh(mp, lp, id=7, category="Toy")
    assert m.face_labels.tolist() == [0, 0, 1, 1] and m.id == 7 and "Toy 7" in repr(m)


def test_labeled_mesh_validation():
    v, f = _grid_mesh(3, 3)
    with pytest.raises(ValueError, match="face_labels has 3 entries but the mesh has 8 faces"):
        LabeledMesh((v, f), [0, 1, 0], ("a", "b"))
    with pytest.raises(ValueError, match="face_labels must be < 2"):
        LabeledMesh((v, f), [0] * 7 + [2], ("a", "b"))
    with pytest.raises(ValueError, match="face_labels must be >= 0"):
        LabeledMesh((v, f), [0] * 7 + [-1], ("a", "b"))
    with pytest.raises(TypeError, match="integer labels"):
        LabeledMesh((v, f), [0.5] * 8, ("a", "b"))
    with pytest.raises(ValueError, match="distinct"):
        LabeledMesh((v, f), [0] * 8, ("a", "a"))
    with pytest.raises(TypeError, match="part_names must be a sequence"):
        LabeledMesh((v, f), [0] * 8, "ab")
    with pytest.raises(ValueError, match="vertex_labels has 2 entries but the mesh has 9 vertices"):
        LabeledMesh((v, f), [0] * 8, ("a",), vertex_labels=[0, 0])
    lm = LabeledMesh((v, f), [0] * 8, ("a",))
    with pytest.raises(ValueError):
        lm.face_labels[0] = 1  # read-only
    assert lm.label_names([0, -1]).tolist() == ["a", ""]
    with pytest.raises(ValueError, match=r"labels must be in -1..0"):
        lm.label_names([1])


# ----------------------------------------------------------------------------- label conversions


@pytest.mark.parametrize("seed", range(4))
def test_face_to_vertex_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    v, f = _grid_mesh(7, 6, jitter=0.3 * (seed % 2), seed=seed)
    labels = rng.integers(-1 if seed == 3 else 0, 4, size=len(f))
    v = np.vstack([v, [[10.0, 10.0, 10.0]]])  # an isolated vertex -> -1
    got = face_to_vertex_labels((v, f), labels, n_labels=4)
    np.testing.assert_array_equal(got, _brute_face_to_vertex(v, f, labels, 4))
    assert got[-1] == -1


def test_face_to_vertex_tie_rules():
    # regular grid: every interior vertex has equal-area faces, so ties are common
    v, f = _grid_mesh(4, 4)
    labels = np.arange(len(f)) % 2
    got = face_to_vertex_labels((v, f), labels)
    np.testing.assert_array_equal(got, _brute_face_to_vertex(v, f, labels, 2))
    # equal totals: label owning the biggest single face wins over a smaller index
    v2 = [[0, 0, 0], [2, 0, 0], [0, 2, 0], [-1, 0, 0], [0, -1, 0], [-1, -1, 0]]
    f2 = [[0, 1, 2], [0, 3, 4], [3, 5, 4]]  # areas 2, 0.5, 0.5 -> vertex 0: label 1 (2) vs label 0 (0.5 + ...)
    assert face_to_vertex_labels((v2, f2), [1, 0, 0]).tolist()[0] == 1
    # two labels with total 1 each at vertex 0; label 1 has one face of area 1, label 0 two of 0.5
    v3 = [[0, 0, 0], [1, 0, 0], [0, 2, 0], [-1, 0, 0], [0, -1, 0], [1, -1, 0]]
    f3 = [[0, 1, 2], [0, 3, 4], [0, 4, 5]]
    assert face_to_vertex_labels((v3, f3), [1, 0, 0]).tolist()[0] == 1
    # full tie (same areas): smallest label index
    v4 = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0]]
    f4 = [[0, 1, 2], [0, 2, 3]]
    assert face_to_vertex_labels((v4, f4), [1, 0]).tolist()[0] == 0
    # zero-area faces fall back to counts
    v5 = [[0, 0, 0], [1, 0, 0], [2, 0, 0]]
    assert face_to_vertex_labels((v5, [[0, 1, 2], [0, 1, 2], [0, 1, 2]]), [2, 1, 2]).tolist() == [2, 2, 2]


def test_face_to_vertex_errors():
    v, f = _grid_mesh(3, 3)
    with pytest.raises(ValueError, match="holds label 3 but n_labels is 2"):
        face_to_vertex_labels((v, f), [3] + [0] * 7, n_labels=2)
    with pytest.raises(ValueError, match="face_labels has 2 entries"):
        face_to_vertex_labels((v, f), [0, 1])
    with pytest.raises(ValueError, match=r">= -1"):
        face_to_vertex_labels((v, f), [-2] + [0] * 7)
    with pytest.raises(TypeError, match="n_labels must be an int"):
        face_to_vertex_labels((v, f), [0] * 8, n_labels=2.5)
    with pytest.raises(TypeError, match="geodesic_tda.Mesh"):
        face_to_vertex_labels(42, [0] * 8)


@pytest.mark.parametrize("seed", range(4))
def test_vertex_to_face_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    v, f = _grid_mesh(6, 6, jitter=0.3, seed=seed)
    labels = rng.integers(-1, 3, size=len(v))
    got = vertex_to_face_labels((v, f), labels)
    np.testing.assert_array_equal(got, _brute_vertex_to_face(v, f, labels))
    # rotating each face's vertex order changes nothing (no exact angle ties here)
    np.testing.assert_array_equal(vertex_to_face_labels((v, f[:, [1, 2, 0]]), labels), got)


def test_vertex_to_face_rules_and_errors():
    v = [[0, 0, 0], [1, 0, 0], [0, 2, 0]]
    f = [[0, 1, 2]]
    assert vertex_to_face_labels((v, f), [4, 4, 1]).tolist() == [4]
    assert vertex_to_face_labels((v, f), [0, 1, 2]).tolist() == [0]  # right angle at vertex 0
    assert vertex_to_face_labels((v, f), [-1, 1, 2]).tolist() == [1]  # angle at 1 > angle at 2
    assert vertex_to_face_labels((v, f), [-1, -1, -1]).tolist() == [-1]
    assert vertex_to_face_labels((v, f), [-1, -1, 5]).tolist() == [5]
    with pytest.raises(ValueError, match="vertex_labels has 2 entries but the mesh has 3 vertices"):
        vertex_to_face_labels((v, f), [0, 1])
    with pytest.raises(ValueError, match=">= -1"):
        vertex_to_face_labels((v, f), [0, 1, -3])


def test_round_trip_on_psb_like_labels():
    h = make_humanoid(1500, seed=5)
    back = vertex_to_face_labels(h, face_to_vertex_labels(h, h.face_labels))
    assert np.mean(back == h.face_labels) > 0.9


# ----------------------------------------------------------------------------- humanoid


@pytest.fixture(scope="module")
def walkers():
    return [make_humanoid(2000, pose=p, seed=i) for i, p in enumerate(HUMANOID_POSES)]


def test_humanoid_is_closed_connected_genus0(walkers):
    for h in walkers:
        assert h.category == "Humanoid" and h.part_names == HUMAN_PARTS
        tm = h.mesh.to_trimesh()
        assert tm.is_watertight and tm.is_winding_consistent
        assert tm.volume > 0  # outward normals
        assert _edge_components(h.faces, h.n_vertices) == 1
        n_edges = len(tm.edges_unique)
        assert h.n_vertices - n_edges + h.n_faces == 2
        assert h.mesh.face_areas().min() > 0
        assert np.unique(np.sort(h.faces, axis=1), axis=0).shape[0] == h.n_faces  # no repeated face
        assert np.all(np.sort(h.faces, axis=1)[:, :2] != np.sort(h.faces, axis=1)[:, 1:])


def test_humanoid_parts_and_size(walkers):
    for h in walkers:
        assert abs(h.n_vertices - 2000) <= 0.15 * 2000
        assert set(h.vertex_labels.tolist()) == set(range(8))
        assert set(h.face_labels.tolist()) == set(range(8))
        lo, hi = h.vertices.min(0), h.vertices.max(0)
        assert 1.2 < hi[2] - lo[2] < 2.1  # a standing or sitting figure, z up
        # the head is on top, the feet at the bottom
        z = h.vertices[:, 2]
        if h.metadata["pose"] != "arms_up" and h.metadata["pose"] != "random":
            assert h.vertex_labels[np.argmax(z)] == HUMAN_PARTS.index("head")
        assert h.vertex_labels[np.argmin(z)] == HUMAN_PARTS.index("foot")
        # labels by construction agree with the majority conversions most of the time
        assert np.mean(face_to_vertex_labels(h, h.face_labels) == h.vertex_labels) > 0.85


@pytest.mark.parametrize("n", [1000, 4000])
def test_humanoid_vertex_count(n):
    h = make_humanoid(n, pose="tpose", seed=1)
    assert abs(h.n_vertices - n) <= 0.15 * n
    assert _edge_components(h.faces, h.n_vertices) == 1


def test_humanoid_deterministic_and_varied():
    a = make_humanoid(1500, pose="walk", seed=3)
    b = make_humanoid(1500, pose="walk", seed=3)
    c = make_humanoid(1500, pose="walk", seed=4)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.faces, b.faces)
    np.testing.assert_array_equal(a.vertex_labels, b.vertex_labels)
    assert a.vertices.shape != c.vertices.shape or not np.allclose(a.vertices, c.vertices)
    t1 = make_humanoid(1500, seed=1, variation=0)
    t2 = make_humanoid(1500, seed=2, variation=0)
    np.testing.assert_array_equal(t1.vertices, t2.vertices)
    m = make_humanoid(1500, seed=np.random.default_rng(0), return_labels=False)
    assert isinstance(m, Mesh)


def test_humanoid_bad_arguments():
    with pytest.raises(ValueError, match="n_vertices must be between 1000"):
        make_humanoid(10)
    with pytest.raises(TypeError, match="n_vertices must be an int"):
        make_humanoid(2000.0)
    with pytest.raises(ValueError, match="pose must be one of 'neutral'"):
        make_humanoid(2000, pose="dance")
    with pytest.raises(TypeError, match="seed must be an int"):
        make_humanoid(2000, seed="x")
    with pytest.raises(ValueError, match="seed must be a non-negative int"):
        make_humanoid(2000, seed=-1)
    with pytest.raises(ValueError, match=r"variation must be a number in \[0, 2\]"):
        make_humanoid(2000, variation=-1)
    with pytest.raises(TypeError, match="return_labels must be True or False"):
        make_humanoid(2000, return_labels="yes")


def test_humanoid_dataset():
    ds = make_humanoid_dataset(3, n_vertices=1200, seed=7)
    assert [m.id for m in ds] == [0, 1, 2]
    assert [m.metadata["pose"] for m in ds] == ["neutral", "walk", "tpose"]
    again = make_humanoid_dataset(2, n_vertices=1200, seed=7)  # mesh i does not depend on n_meshes
    for x, y in zip(ds, again):
        np.testing.assert_array_equal(x.vertices, y.vertices)
    other = make_humanoid_dataset(1, n_vertices=1200, seed=8)
    assert other[0].vertices.shape != ds[0].vertices.shape or not np.allclose(other[0].vertices, ds[0].vertices)
    sit = make_humanoid_dataset(2, n_vertices=1200, seed=0, poses=["sit"])
    assert all(m.metadata["pose"] == "sit" for m in sit)
    with pytest.raises(ValueError, match="poses\\[i\\] must be one of"):
        make_humanoid_dataset(1, poses=["fly"])
    with pytest.raises(ValueError, match="poses is empty"):
        make_humanoid_dataset(1, poses=[])
    with pytest.raises(TypeError, match="poses must be a sequence"):
        make_humanoid_dataset(1, poses="sit")
    with pytest.raises(ValueError, match="n_meshes must be >= 1"):
        make_humanoid_dataset(0)
    with pytest.raises(TypeError, match="seed must be a non-negative int"):
        make_humanoid_dataset(1, seed=1.5)


# ----------------------------------------------------------------------------- reposing


@pytest.fixture(scope="module")
def standing():
    return make_humanoid(1200, pose="neutral", seed=0)


def _edge_lengths(v, faces):
    e = np.unique(np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1), axis=0)
    return np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1)


@pytest.mark.parametrize("pose", ["walk", "tpose", {"elbow": 40, "knee": (5, 30)}])
def test_repose_keeps_triangulation_and_labels(standing, pose):
    from geodesic_tda.datasets import repose_humanoid

    h = standing
    w = repose_humanoid(h, pose)
    assert w.n_vertices == h.n_vertices and np.array_equal(w.faces, h.faces)
    assert np.array_equal(w.vertex_labels, h.vertex_labels) and np.array_equal(w.face_labels, h.face_labels)
    assert w.part_names == h.part_names and w.category == "Humanoid" and w.id == h.id
    assert np.isfinite(w.vertices).all()
    assert np.linalg.norm(w.vertices - h.vertices, axis=1).max() > 0.15  # it moved
    # near-isometric: most edges keep their length, the area barely changes
    l0, l1 = _edge_lengths(h.vertices, h.faces), _edge_lengths(w.vertices, w.faces)
    rel = np.abs(l1 - l0) / l0
    assert np.median(rel) < 0.05 and np.quantile(rel, 0.9) < 0.25
    assert abs(w.mesh.area() / h.mesh.area() - 1) < 0.03
    assert w.mesh.face_areas().min() > 0
    assert w.metadata["reposed_from"] == "neutral"
    assert w.metadata["pose"] == (pose if isinstance(pose, str) else "custom")


def test_repose_follows_the_target_skeleton(standing):
    """The reposed vertices lie on the target pose's implicit surface about as well as
    the original ones lie on their own, and far better than the original ones do."""
    from geodesic_tda import datasets as D

    h = standing
    w = D.repose_humanoid(h, "walk")
    m = w.metadata
    src, _, _ = D._build_skeleton(h.metadata["angles_deg"], m["lengths"], m["thickness"], m["toe_out_deg"])
    dst, _, _ = D._build_skeleton(m["angles_deg"], m["lengths"], m["thickness"], m["toe_out_deg"])
    on_own = np.median(np.abs(D._field(src, h.vertices, 0.02)))
    on_target = np.median(np.abs(D._field(dst, w.vertices, 0.02)))
    unmoved = np.median(np.abs(D._field(dst, h.vertices, 0.02)))
    assert on_target < 1.1 * on_own + 1e-3
    assert on_target < 0.5 * unmoved
    # the rest of the torso-and-head bone moves rigidly: the head keeps its shape exactly
    head = np.flatnonzero((h.vertex_labels == HUMAN_PARTS.index("head")) & (h.vertices[:, 2] > h.vertices[:, 2].max() - 0.1))
    assert head.size > 10
    d0 = np.linalg.norm(h.vertices[head, None] - h.vertices[None, head], axis=2)
    d1 = np.linalg.norm(w.vertices[head, None] - w.vertices[None, head], axis=2)
    np.testing.assert_allclose(d1, d0, atol=1e-9)


def test_repose_identity_and_determinism(standing):
    from geodesic_tda.datasets import repose_humanoid

    h = standing
    same = repose_humanoid(h, {})  # the humanoid's own angles: nothing moves
    np.testing.assert_allclose(same.vertices, h.vertices, atol=1e-12)
    a, b = repose_humanoid(h, "random", seed=3), repose_humanoid(h, "random", seed=3)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    c = repose_humanoid(h, "random", seed=4)
    assert not np.allclose(a.vertices, c.vertices)
    # blending smooths the joints: without it, some edges at the joints stretch far more
    rigid = repose_humanoid(h, "walk", blend=0)
    smooth = repose_humanoid(h, "walk")
    l0 = _edge_lengths(h.vertices, h.faces)
    worst = [(np.abs(_edge_lengths(x.vertices, x.faces) - l0) / l0).max() for x in (rigid, smooth)]
    assert worst[1] < worst[0]
    again = repose_humanoid(smooth, "sit")  # a reposed humanoid can be reposed again
    assert again.metadata["reposed_from"] == "walk" and np.array_equal(again.faces, h.faces)


def test_repose_errors(standing):
    from geodesic_tda.datasets import repose_humanoid

    h = standing
    with pytest.raises(TypeError, match="humanoid must be a LabeledMesh"):
        repose_humanoid(h.mesh, "walk")
    bare = LabeledMesh(h.mesh, h.face_labels, h.part_names)
    with pytest.raises(ValueError, match="metadata lacks 'angles_deg'"):
        repose_humanoid(bare, "walk")
    with pytest.raises(ValueError, match="pose must be one of 'neutral'"):
        repose_humanoid(h, "dance")
    with pytest.raises(TypeError, match="pose must be a pose name"):
        repose_humanoid(h, 3)
    with pytest.raises(ValueError, match="unknown joint angle 'wrist'"):
        repose_humanoid(h, {"wrist": 10})
    with pytest.raises(ValueError, match=r"pose\['elbow'\] must be one angle or a \(left, right\) pair"):
        repose_humanoid(h, {"elbow": (1, 2, 3)})
    with pytest.raises(ValueError, match=r"pose\['knee'\] must be finite angles"):
        repose_humanoid(h, {"knee": float("nan")})
    with pytest.raises(ValueError, match="blend must be a finite number >= 0"):
        repose_humanoid(h, "walk", blend=-1)
