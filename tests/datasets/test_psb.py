"""The Labeled PSB reader and writer: the sample data, synthetic folders, bad files."""

from __future__ import annotations

import gzip
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import PSB_ROOT

from geodesic_tda import Mesh
from geodesic_tda.datasets import (
    HUMAN_PARTS,
    load_labeled_mesh,
    load_labeled_psb,
    read_face_labels,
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

