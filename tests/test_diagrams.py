"""DiagramSet (the ragged container and its files), and the test references themselves.

The references in ``reference.py`` (GUDHI and a plain union-find) are checked
against each other and against hand-computed diagrams here, so that the engine
tests compare against something trustworthy.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import given
from reference import (
    assert_same_diagram,
    edge_graph,
    gudhi_diagram,
    reference_distances,
    sort_pairs,
    union_find_diagram,
)
from strategies import meshes

from geodesic_tda import DiagramSet

INF = np.inf


@pytest.fixture
def dset() -> DiagramSet:
    diagrams = [
        np.array([[-3.0, INF], [-2.0, -1.0], [-1.5, -0.5]]),
        np.empty((0, 2)),
        np.array([[-1.0, INF]]),
        np.array([[-4.0, INF], [-2.5, 0.0]]),
        np.empty((0, 2)),
    ]
    return DiagramSet.from_list(diagrams, basepoints=[10, 11, 12, 13, 14], metadata={"essential": "inf"})


# -- container -------------------------------------------------------------------------
def test_layout(dset):
    assert len(dset) == 5 and dset.n_pairs == 6
    assert dset.pairs.dtype == np.float64 and dset.pairs.shape == (6, 2)
    assert dset.offsets.dtype == np.int64 and dset.offsets.tolist() == [0, 3, 3, 4, 6, 6]
    assert dset.basepoints.dtype == np.int64 and dset.basepoints.tolist() == [10, 11, 12, 13, 14]
    assert dset.sizes.tolist() == [3, 0, 1, 2, 0]
    assert dset.diagram_index.tolist() == [0, 0, 0, 2, 3, 3]


def test_items_are_views(dset):
    for i in range(len(dset)):
        d = dset[i]
        assert d.shape == (dset.sizes[i], 2) and d.dtype == np.float64
        if d.size:
            assert np.shares_memory(d, dset.pairs)
    np.testing.assert_array_equal(dset[-2], dset[3])
    with pytest.raises(IndexError, match="diagram index 5 out of range for a set of 5"):
        dset[5]
    with pytest.raises(IndexError, match="out of range"):
        dset[-6]


def test_set_is_read_only(dset):
    """ds[0] was a writable view: writing to it changed ds.pairs."""
    before = dset.pairs.copy()
    views = [dset[0], next(iter(dset)), dset.to_list()[0], dset.pairs, dset.offsets, dset.basepoints]
    for view in views:
        with pytest.raises(ValueError, match="read-only"):
            view[0] = 0
    np.testing.assert_array_equal(dset.pairs, before)
    copy = dset[0].copy()
    copy[0, 0] = 5.0  # a copy is the caller's
    assert dset[0][0, 0] == -3.0


def test_set_does_not_freeze_the_callers_arrays():
    pairs, offsets = np.array([[-1.0, INF]]), np.array([0, 1])
    ds = DiagramSet(pairs, offsets)
    pairs[0, 0] = -2.0  # still writable (a view is shared, as np.asarray would)
    assert pairs.flags.writeable and offsets.flags.writeable and ds[0][0, 0] == -2.0


@pytest.mark.parametrize(
    "diagram, match",
    [
        ([[-1.0, np.nan]], r"diagram 1 has the point \[-1.0, nan\] \(pair 0\); births must be finite"),
        ([[0.0, 1.0], [np.nan, np.nan]], r"diagram 1 has the point \[nan, nan\] \(pair 1\)"),
        ([[INF, INF]], r"diagram 1 has the point \[inf, inf\] \(pair 0\)"),
        ([[-INF, 0.0]], r"diagram 1 has the point \[-inf, 0.0\] \(pair 0\)"),
        ([[-1.0, -INF]], r"diagram 1 has the point \[-1.0, -inf\] \(pair 0\)"),
    ],
)
def test_from_list_rejects_bad_values(diagram, match):
    with pytest.raises(ValueError, match=match):
        DiagramSet.from_list([np.zeros((1, 2)), np.array(diagram)])


@pytest.mark.parametrize(
    "pairs, match",
    [
        ([[-1.0, INF], [-2.0, np.nan]], r"diagram 1 has the point \[-2.0, nan\] \(pair 0\)"),
        ([[-1.0, INF], [-INF, 1.0]], r"diagram 1 has the point \[-inf, 1.0\] \(pair 0\)"),
    ],
)
def test_constructor_rejects_bad_values(pairs, match):
    with pytest.raises(ValueError, match=match):
        DiagramSet(np.array(pairs), [0, 1, 2])


def test_constructor_rejects_negative_basepoints():
    with pytest.raises(ValueError, match="basepoints must be vertex indices >= 0, but basepoint 1 is -5"):
        DiagramSet(np.zeros((2, 2)), [0, 1, 2], [0, -5])


def test_to_list_and_from_list_round_trip(dset):
    lst = dset.to_list()
    assert [d.shape[0] for d in lst] == [3, 0, 1, 2, 0]
    assert all(d.shape == (d.shape[0], 2) for d in lst)
    back = DiagramSet.from_list(lst, basepoints=dset.basepoints)
    assert back == dset
    assert list(iter(dset))[3].tolist() == [[-4.0, INF], [-2.5, 0.0]]


def test_from_list_accepts_lists_and_empty():
    ds = DiagramSet.from_list([[[-1, 0]], [], np.zeros((0, 2))])
    assert ds.sizes.tolist() == [1, 0, 0] and ds.basepoints.tolist() == [0, 1, 2]
    assert len(DiagramSet.from_list([])) == 0


def test_from_list_rejects_bad_shape():
    with pytest.raises(ValueError, match=r"diagram 1 must have shape \(m, 2\), got shape \(2, 3\)"):
        DiagramSet.from_list([np.zeros((1, 2)), np.zeros((2, 3))])


@pytest.mark.parametrize(
    "pairs, offsets, basepoints, match",
    [
        (np.zeros((3, 3)), [0, 3], None, r"pairs must have shape \(N, 2\)"),
        (np.zeros((3, 2)), [0, 2], None, "end at len"),
        (np.zeros((3, 2)), [1, 3], None, "start at 0"),
        (np.zeros((3, 2)), [0, 2, 1, 3], None, "non-decreasing"),
        (np.zeros((3, 2)), [0.0, 3.0], None, "offsets must be a 1-D integer array"),
        (np.zeros((3, 2)), [], None, "offsets must be a 1-D integer array"),
        (np.zeros((3, 2)), [0, 3], [1, 2], "basepoints must be a 1-D integer array of length 1"),
    ],
)
def test_constructor_rejects(pairs, offsets, basepoints, match):
    with pytest.raises(ValueError, match=match):
        DiagramSet(pairs, offsets, basepoints)


def test_subset(dset):
    sub = dset.subset([3, 0, 1])
    assert sub.basepoints.tolist() == [13, 10, 11]
    assert sub.to_list()[0].tolist() == dset[3].tolist()
    assert sub.to_list()[1].tolist() == dset[0].tolist()
    assert sub[2].shape == (0, 2)
    assert dset.subset([]).n_pairs == 0 and len(dset.subset([])) == 0
    assert dset.subset(np.array([True, False, False, False, True])).basepoints.tolist() == [10, 14]
    assert dset[1:4].basepoints.tolist() == [11, 12, 13]
    assert dset[[-1, 0]].basepoints.tolist() == [14, 10]
    with pytest.raises(IndexError, match="out of range for a set of 5"):
        dset.subset([5])


def test_concatenate(dset):
    joined = DiagramSet.concatenate([dset, dset.subset([2]), DiagramSet.from_list([])])
    assert len(joined) == 6
    assert joined.basepoints.tolist() == [10, 11, 12, 13, 14, 12]
    assert [a.tolist() for a in joined.to_list()] == [a.tolist() for a in dset.to_list()] + [dset[2].tolist()]
    assert len(DiagramSet.concatenate([])) == 0


def test_finite_and_essential(dset):
    fin = dset.finite()
    assert fin.basepoints.tolist() == dset.basepoints.tolist()
    assert fin.sizes.tolist() == [2, 0, 0, 1, 0]  # trailing empty diagram included
    assert np.isfinite(fin.pairs).all()
    assert fin[0].tolist() == [[-2.0, -1.0], [-1.5, -0.5]]
    ess = dset.essential()
    assert ess.sizes.tolist() == [1, 0, 1, 1, 0]
    assert ess.pairs[:, 0].tolist() == [-3.0, -1.0, -4.0]
    empty = DiagramSet.from_list([np.empty((0, 2))] * 3)
    assert empty.finite().sizes.tolist() == [0, 0, 0]


def test_to_padded(dset):
    padded = dset.to_padded()
    assert padded.shape == (5, 3, 2)
    for i, d in enumerate(dset):
        np.testing.assert_array_equal(padded[i, : len(d)], d)
        assert np.isnan(padded[i, len(d) :]).all()
    assert (dset.to_padded(fill=-7.0)[1] == -7.0).all()
    assert DiagramSet.from_list([]).to_padded().shape == (0, 0, 2)


# -- files -----------------------------------------------------------------------------
def test_save_load_round_trip(dset, tmp_path):
    path = tmp_path / "dgms.npz"
    assert dset.save(path) == path
    back = DiagramSet.load(path)
    assert back == dset
    assert back.metadata == {"essential": "inf"}
    assert back.pairs.dtype == np.float64 and back.offsets.dtype == np.int64
    assert np.isinf(back[0][0, 1])
    DiagramSet.load(DiagramSet.from_list([]).save(tmp_path / "empty.npz"))  # empty set
    assert sorted(os.listdir(tmp_path)) == ["dgms.npz", "empty.npz"]  # no stray temp files


def test_save_overwrites(dset, tmp_path):
    path = tmp_path / "dgms.npz"
    dset.save(path)
    dset.subset([0]).save(path)
    assert len(DiagramSet.load(path)) == 1
    assert os.listdir(tmp_path) == ["dgms.npz"]


def test_save_into_missing_directory(dset, tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        dset.save(tmp_path / "nope" / "d.npz")


@pytest.mark.parametrize("error", [RuntimeError, KeyboardInterrupt])
def test_failed_save_keeps_the_old_file(dset, tmp_path, monkeypatch, error):
    path = tmp_path / "dgms.npz"
    dset.save(path)
    before = path.read_bytes()

    def broken_savez(fh, **arrays):
        fh.write(b"PK\x03\x04 half a zip file")
        raise error("disk full")

    monkeypatch.setattr(np, "savez", broken_savez)
    with pytest.raises(error, match="disk full"):
        dset.subset([0]).save(path)
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert DiagramSet.load(path) == dset
    assert os.listdir(tmp_path) == ["dgms.npz"], "a temporary file was left behind"


def test_load_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such diagram file.*absent.npz"):
        DiagramSet.load(tmp_path / "absent.npz")


def test_load_foreign_npz(tmp_path):
    path = tmp_path / "foreign.npz"
    np.savez(path, x=np.arange(3))
    with pytest.raises(ValueError, match="foreign.npz.*is not a geodesic_tda DiagramSet file"):
        DiagramSet.load(path)


def test_load_bare_npy(tmp_path):
    path = tmp_path / "bare.npz"
    with open(path, "wb") as fh:
        np.save(fh, np.arange(3))
    with pytest.raises(ValueError, match="bare.npz.*is not a geodesic_tda DiagramSet file"):
        DiagramSet.load(path)


def test_load_garbage_file(tmp_path):
    path = tmp_path / "garbage.npz"
    path.write_bytes(b"this is not a zip file at all\x00\x01")
    with pytest.raises(ValueError, match=r"garbage.npz' is not a geodesic_tda DiagramSet file \(not a .npz archive"):
        DiagramSet.load(path)


def test_load_text_file(tmp_path):
    """A text file named .npz was reported as 'contains pickled (object) data'."""
    path = tmp_path / "notes.npz"
    path.write_text("basepoint,birth,death\n0,-1.0,inf\n")
    with pytest.raises(ValueError, match=r"notes.npz' is not a geodesic_tda DiagramSet file \(not a .npz archive: "
                                         r"it starts with b'base'\)$"):
        DiagramSet.load(path)


def test_load_empty_file(tmp_path):
    path = tmp_path / "empty.npz"
    path.write_bytes(b"")
    with pytest.raises(ValueError, match=r"empty.npz' is not a geodesic_tda DiagramSet file \(not a .npz archive: it starts with b''"):
        DiagramSet.load(path)


def test_load_directory(tmp_path):
    (tmp_path / "d.npz").mkdir()
    with pytest.raises(IsADirectoryError, match="d.npz' is a directory"):
        DiagramSet.load(tmp_path / "d.npz")


def _save_raw(path, **changes):
    arrays = {"format": np.array("geodesic_tda.DiagramSet"), "format_version": np.array(1),
              "pairs": np.array([[-2.0, INF], [-1.0, -0.5]]), "offsets": np.array([0, 2]),
              "basepoints": np.array([3]), "metadata": np.array("{}")}
    arrays.update(changes)
    np.savez(path, **{k: v for k, v in arrays.items() if v is not None})
    return path


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"pairs": np.array([[-2.0, INF], [np.nan, -0.5]])}, r"corrupt: diagram 0 has the point \[nan, -0.5\] \(pair 1\); "
                                                             r"births must be finite and deaths finite or \+inf \(no nan\)"),
        ({"pairs": np.array([[-INF, INF], [-1.0, -0.5]])}, r"corrupt: diagram 0 has the point \[-inf, inf\] \(pair 0\)"),
        ({"pairs": np.array([[-2.0, -INF], [-1.0, -0.5]])}, r"corrupt: diagram 0 has the point \[-2.0, -inf\] \(pair 0\)"),
        ({"basepoints": np.array([-1])}, r"corrupt: basepoints must be vertex indices >= 0, but basepoint 0 is -1"),
        ({"offsets": np.array([0, 3])}, r"corrupt: offsets must start at 0.*end at len\(pairs\) = 2"),
        ({"offsets": np.array([1, 2])}, r"corrupt: offsets must start at 0"),
        ({"offsets": np.array([0, 2, 1, 2]), "basepoints": np.array([0, 1, 2])}, "corrupt: offsets must .*non-decreasing"),
        ({"offsets": np.array([0.0, 2.0])}, "corrupt: offsets must be a 1-D integer array"),
        ({"offsets": np.array([0, 2], dtype=np.uint64) + np.uint64(2**63)}, "corrupt: offsets must"),
        ({"pairs": np.array([["-2", "inf"], ["-1", "-0.5"]])}, r"corrupt: pairs are an array .*<U4, expected float64"),
        ({"pairs": np.array([-2.0, INF])}, r"corrupt: pairs must have shape \(N, 2\)"),
        ({"basepoints": np.array([0.5])}, "corrupt: basepoints must be a 1-D integer array"),
        ({"format_version": np.array("1")}, "corrupt: format_version is an array"),
        ({"metadata": np.array("{not json")}, "corrupt: its metadata is not JSON"),
        ({"metadata": np.array("[1, 2]")}, "corrupt: its metadata is list"),
        ({"format": np.array(b"geodesic_tda.DiagramSet")}, "is not a geodesic_tda DiagramSet file$"),
        ({"basepoints": None}, r"not a readable DiagramSet file: it has no 'basepoints' array"),
    ],
)
def test_load_refuses_bad_content(tmp_path, changes, match):
    path = _save_raw(tmp_path / "bad.npz", **changes)
    with pytest.raises(ValueError, match=match):
        DiagramSet.load(path)


def test_load_refuses_a_header_asking_for_more_than_the_file_holds(tmp_path):
    """A corrupt npy header (in an archive with a correct CRC) must not make the loader
    allocate what it says."""
    import io
    import zipfile

    path = _save_raw(tmp_path / "big.npz")
    with zipfile.ZipFile(path) as zf:
        members = {name: zf.read(name) for name in zf.namelist()}
    lying = io.BytesIO()
    np.lib.format.write_array_header_1_0(lying, {"descr": "<f8", "fortran_order": False, "shape": (10**11, 2)})
    members["pairs.npy"] = lying.getvalue() + np.zeros(4).tobytes()
    with zipfile.ZipFile(path, "w") as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    with pytest.raises(ValueError, match=r"big.npz' is not a readable DiagramSet file: array 'pairs' says shape "
                                         r"\(100000000000, 2\) but its member has only \d+ bytes"):
        DiagramSet.load(path)


def test_load_refuses_object_arrays(tmp_path):
    path = _save_raw(tmp_path / "obj.npz")
    arrays = {k: v for k, v in np.load(path).items()}
    arrays["pairs"] = np.array([[-2.0, INF], [-1.0, -0.5]], dtype=object)
    np.savez(path, **arrays)
    with pytest.raises(ValueError, match="obj.npz' is not a readable DiagramSet file: array 'pairs' holds Python objects"):
        DiagramSet.load(path)


def test_load_compressed_and_corrupt_stream(tmp_path):
    path = tmp_path / "c.npz"
    np.savez_compressed(path, format=np.array("geodesic_tda.DiagramSet"), format_version=np.array(1),
                        pairs=np.zeros((500, 2)) - 1.0, offsets=np.array([0, 500]), basepoints=np.array([0]))
    assert len(DiagramSet.load(path)) == 1  # a compressed archive of the right arrays loads
    raw = bytearray(path.read_bytes())
    start = raw.index(b"pairs.npy") + 40
    raw[start : start + 20] = bytes(20)
    path.write_bytes(bytes(raw))
    with pytest.raises(ValueError, match="c.npz' is not a readable DiagramSet file"):
        DiagramSet.load(path)


def test_load_truncated_file(dset, tmp_path):
    path = tmp_path / "truncated.npz"
    dset.save(path)
    raw = path.read_bytes()
    path.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(ValueError, match="truncated.npz.*not a readable DiagramSet file"):
        DiagramSet.load(path)


def test_load_file_with_missing_member(dset, tmp_path):
    path = tmp_path / "partial.npz"
    np.savez(path, format=np.array("geodesic_tda.DiagramSet"), format_version=np.array(1), pairs=dset.pairs)
    with pytest.raises(ValueError, match="partial.npz.*not a readable DiagramSet file"):
        DiagramSet.load(path)


def test_load_inconsistent_file(dset, tmp_path):
    path = tmp_path / "inconsistent.npz"
    np.savez(
        path,
        format=np.array("geodesic_tda.DiagramSet"),
        format_version=np.array(1),
        pairs=dset.pairs,
        offsets=np.array([0, 2, 99]),
        basepoints=np.array([0, 1]),
        metadata=np.array("{}"),
    )
    with pytest.raises(ValueError, match="inconsistent.npz.*is corrupt"):
        DiagramSet.load(path)


def test_load_newer_format_version(dset, tmp_path):
    path = tmp_path / "future.npz"
    dset.save(path)
    with np.load(path) as z:
        arrays = dict(z)
    arrays["format_version"] = np.array(99)
    np.savez(path, **arrays)
    with pytest.raises(ValueError, match="future.npz.*format version 99.*upgrade"):
        DiagramSet.load(path)


def test_load_corrupt_member(dset, tmp_path):
    path = tmp_path / "corrupt.npz"
    dset.save(path)
    # scribble over the start of the last member (metadata.npy) inside the uncompressed zip
    raw = bytearray(path.read_bytes())
    start = raw.rindex(b"\x93NUMPY")
    raw[start : start + 10] = b"\xff" * 10
    path.write_bytes(bytes(raw))
    with pytest.raises(ValueError, match="corrupt.npz"):
        DiagramSet.load(path)


# -- the references --------------------------------------------------------------------
def test_references_on_the_bowtie(bowtie):
    edges, _ = edge_graph(bowtie.vertices, bowtie.faces)
    d = reference_distances(bowtie.vertices, bowtie.faces, [0])[0]
    np.testing.assert_allclose(d, [0, 1, 1, 2, 2], atol=1e-15)
    expected = {"inf": [[-2, INF], [-1, 0]], "drop": [[-1, 0]], "finite": [[-2, 0], [-1, 0]]}
    for essential, pairs in expected.items():
        for ref in (gudhi_diagram, union_find_diagram):
            assert_same_diagram(ref(edges, d, essential), pairs, atol=1e-15, what=ref.__name__)
    # the finite pair has persistence 1: min_persistence 1.0 drops it, 0.999 keeps it
    for ref in (gudhi_diagram, union_find_diagram):
        assert ref(edges, d, "inf", 1.0).tolist() == [[-2, INF]]
        assert len(ref(edges, d, "inf", 0.999)) == 2


def test_references_skip_unreachable_vertices(two_tetrahedra):
    v, f = two_tetrahedra.vertices, two_tetrahedra.faces
    edges, _ = edge_graph(v, f)
    d = reference_distances(v, f, [5])[0]
    assert np.isinf(d[:4]).all() and np.isfinite(d[4:]).all()
    a = 2 * np.sqrt(2)
    for ref in (gudhi_diagram, union_find_diagram):
        assert_same_diagram(ref(edges, d), [[-a, INF]], atol=1e-12)


def test_reference_edge_graph_ignores_repeated_vertices(degenerate_mesh, tetrahedron):
    e1, l1 = edge_graph(degenerate_mesh.vertices, degenerate_mesh.faces)
    e2, l2 = edge_graph(tetrahedron.vertices, tetrahedron.faces)
    assert e1.tolist() == e2.tolist() == [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]
    np.testing.assert_allclose(l1, 2 * np.sqrt(2))


@given(meshes())
def test_gudhi_reference_agrees_with_union_find(mesh):
    """Two independent computations of the same diagrams agree exactly."""
    v, f = mesh
    edges, _ = edge_graph(v, f)
    basepoints = np.random.default_rng(len(v)).choice(len(v), size=min(len(v), 12), replace=False)
    dist = reference_distances(v, f, np.arange(len(v)))
    for x in basepoints:
        for essential, mp in (("inf", 0.0), ("drop", 0.0), ("finite", 0.0), ("inf", 0.05)):
            a = gudhi_diagram(edges, dist[x], essential, mp)
            b = union_find_diagram(edges, dist[x], essential, mp)
            assert_same_diagram(a, b, atol=0.0, what=f"basepoint {x}, {essential}, {mp}")
        assert np.isinf(a[:, 1]).sum() == 1


def test_sort_pairs():
    assert sort_pairs([[2, 3], [1, INF], [1, 2]]).tolist() == [[1, 2], [1, INF], [2, 3]]
    assert sort_pairs(np.empty((0, 2))).shape == (0, 2)


def test_saved_files_get_the_usual_permissions(tmp_path):
    """atomic_write must not leave mkstemp's private 0600 mode behind."""
    import os

    mask = os.umask(0o022)
    try:
        path = DiagramSet.from_list([np.zeros((1, 2))]).save(tmp_path / "d.npz")
    finally:
        os.umask(mask)
    assert (os.stat(path).st_mode & 0o777) == 0o644
