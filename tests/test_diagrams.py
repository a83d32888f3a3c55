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
    with pytest.raises(ValueError, match="garbage.npz.*not a readable DiagramSet file"):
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
