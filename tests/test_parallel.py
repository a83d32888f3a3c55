"""compute_dataset, compute_to_disk and DiagramStore against the serial engine.

The reference is ``MeshGraph(mesh).diagrams(basepoints, **options)`` computed
in one call: every parallel, chunked, distributed or on-disk path must give
exactly the same DiagramSet (``np.array_equal`` of pairs, offsets and
basepoints), in input order. Meshes are small (tens to a few hundred
vertices) so the whole file runs in seconds; the Dask test starts a real
two-process LocalCluster.
"""

from __future__ import annotations

import json
import warnings

import joblib
import numpy as np
import pytest
import trimesh

import geodesic_tda as gt
from geodesic_tda import parallel
from geodesic_tda.diagrams import DiagramSet
from geodesic_tda.parallel import DatasetResult, DiagramStore, compute_dataset, compute_to_disk
from geodesic_tda.vectorize import Landscape


def _shuffled(mesh: gt.Mesh, seed: int) -> gt.Mesh:
    rng = np.random.default_rng(seed)
    perm = rng.permutation(mesh.n_vertices)
    inv = np.empty_like(perm)
    inv[perm] = np.arange(perm.size)
    return gt.Mesh(mesh.vertices[perm], inv[mesh.faces][rng.permutation(mesh.n_faces)])


@pytest.fixture(scope="module")
def meshes() -> list[gt.Mesh]:
    """Four small meshes of different sizes (42 to 162 vertices), one scaled and shuffled."""
    a = trimesh.creation.icosphere(subdivisions=1)
    b = trimesh.creation.icosphere(subdivisions=2)
    c = trimesh.creation.capsule(height=2.0, radius=0.5, count=[8, 8])
    out = [gt.as_mesh(a), gt.as_mesh(b), gt.as_mesh(c)]
    out.append(_shuffled(gt.Mesh(out[1].vertices * [1.0, 2.0, 0.5], out[1].faces), seed=3))
    return out


def _reference(meshes, basepoints=None, **options):
    if basepoints is None:
        basepoints = [None] * len(meshes)
    return [gt.MeshGraph(m).diagrams(b, n_threads=1, **options) for m, b in zip(meshes, basepoints)]


def _assert_same(got, expected):
    assert len(got) == len(expected)
    for g, e in zip(got, expected):
        assert isinstance(g, DiagramSet)
        np.testing.assert_array_equal(g.pairs, e.pairs)
        np.testing.assert_array_equal(g.offsets, e.offsets)
        np.testing.assert_array_equal(g.basepoints, e.basepoints)


# ----------------------------------------------------------------------- compute_dataset
@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"chunk_size": 1},
        {"chunk_size": 17, "n_jobs": 2},
        {"chunk_size": 40, "n_jobs": 2, "n_threads": 2},
        {"chunk_size": 10_000, "n_jobs": -1},
    ],
    ids=["default", "chunk1", "threads2", "threads2x2", "one-chunk"],
)
def test_equals_serial_engine(meshes, kwargs):
    _assert_same(compute_dataset(meshes, progress=False, **kwargs), _reference(meshes))


def test_processes_backend(meshes):
    got = compute_dataset(meshes, n_jobs=2, backend="processes", chunk_size=50, progress=False)
    _assert_same(got, _reference(meshes))


def test_joblib_backend_context(meshes):
    with joblib.parallel_backend("threading", n_jobs=2):
        got = compute_dataset(meshes, chunk_size=25, progress=False)
    _assert_same(got, _reference(meshes))


def test_options_and_basepoints(meshes):
    bps = [[0, 5, 3], None, np.arange(0, meshes[2].n_vertices, 7), 11]
    opts = {"essential": "drop", "min_persistence": 0.01, "max_pairs": 3}
    got = compute_dataset(meshes, basepoints=bps, chunk_size=2, progress=False, **opts)
    _assert_same(got, _reference(meshes, bps, **opts))
    assert got[0].metadata == {"essential": "drop", "min_persistence": 0.01, "max_pairs": 3}
    np.testing.assert_array_equal(got[0].basepoints, [0, 5, 3])


def test_inputs_paths_meshgraphs_trimesh(meshes, tmp_path):
    p = tmp_path / "m.off"
    meshes[0].to_trimesh().export(p)
    graph = gt.MeshGraph(meshes[1])
    got = compute_dataset([str(p), graph, meshes[2].to_trimesh(),
                           (meshes[3].vertices, meshes[3].faces)], progress=False)
    _assert_same(got, _reference([gt.load_mesh(p), meshes[1], meshes[2], meshes[3]]))


def test_several_components_warn_once_per_mesh(two_tetrahedra, tetrahedron):
    with pytest.warns(gt.SeveralComponentsWarning):
        ref = gt.MeshGraph(two_tetrahedra).diagrams()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        got = compute_dataset([tetrahedron, two_tetrahedra], chunk_size=3, progress=False)
    msgs = [str(w.message) for w in caught if issubclass(w.category, gt.SeveralComponentsWarning)]
    assert len(msgs) == 1 and msgs[0].startswith("mesh 1 has 2 connected components")
    _assert_same(got[1:], [ref])


def test_progress_bars(meshes, capsys):
    compute_dataset(meshes[:2], chunk_size=20, progress=True)
    err = capsys.readouterr().err
    assert "meshes" in err and "chunks" in err
    compute_dataset(meshes[:2], chunk_size=20, progress=False)
    assert capsys.readouterr().err == ""


def test_vectorizer_unfitted_is_fitted_on_all_diagrams(meshes):
    vec = Landscape(num_landscapes=2, resolution=10)
    res = compute_dataset(meshes, vectorizer=vec, chunk_size=30, progress=False, essential="drop")
    assert isinstance(res, DatasetResult)
    ref = _reference(meshes, essential="drop")
    _assert_same(res.diagrams, ref)
    # reference: gudhi-style fit on everything, then transform each mesh
    expected = Landscape(num_landscapes=2, resolution=10).fit(DiagramSet.concatenate(ref))
    for X, d in zip(res.features, ref):
        np.testing.assert_array_equal(X, expected.transform(d))
    assert res.vectorizer is not vec and not hasattr(vec, "grid_")  # the given one is untouched


def test_vectorizer_fitted_is_used_as_is(meshes):
    vec = Landscape(num_landscapes=1, resolution=5, sample_range=(-3.0, 0.0)).fit([np.zeros((0, 2))])
    diagrams, features, fitted = compute_dataset(meshes[:2], vectorizer=vec, progress=False,
                                                 essential="drop")
    assert fitted is vec
    np.testing.assert_array_equal(features[1], vec.transform(diagrams[1]))
    assert features[0].shape == (meshes[0].n_vertices, 5)


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        ({"essentials": "inf"}, TypeError, "unknown diagram option.*'essentials'"),
        ({"essential": "none"}, ValueError, "essential must be one of"),
        ({"min_persistence": -1.0}, ValueError, "min_persistence must be a finite number >= 0"),
        ({"max_pairs": 0}, ValueError, "max_pairs must be >= 1"),
        ({"chunk_size": 0}, ValueError, "chunk_size must be >= 1"),
        ({"chunk_size": 2.5}, TypeError, "chunk_size must be an int"),
        ({"n_jobs": 0}, ValueError, "n_jobs must be a non-zero int or None, got 0"),
        ({"n_threads": 0}, ValueError, "n_threads must be >= 1"),
        ({"progress": "yes"}, TypeError, "progress must be True or False"),
        ({"backend": 3}, TypeError, "backend must be a string"),
        ({"client": object()}, TypeError, "client must be a dask.distributed.Client, got object"),
        ({"vectorizer": len}, TypeError, "vectorizer must be a scikit-learn transformer"),
        ({"basepoints": [None]}, ValueError, r"one entry per mesh \(2 meshes\), got 1"),
        ({"basepoints": 3}, TypeError, "basepoints must be None .* or a sequence"),
        ({"basepoints": [None, [999]]}, IndexError, r"basepoints\[1\] must be in 0..41"),
    ],
)
def test_argument_errors(meshes, kwargs, exc, match):
    kwargs = {"progress": False, **kwargs}
    with pytest.raises(exc, match=match):
        compute_dataset([meshes[1], meshes[0]], **kwargs)


@pytest.mark.parametrize(
    "meshes_arg, exc, match",
    [
        ("mesh.off", TypeError, "got a single str: wrap it in a list"),
        ([], ValueError, "meshes_or_paths is empty"),
        (np.zeros((4, 3)), TypeError, "must be a sequence of meshes"),
        ([3], TypeError, r"meshes_or_paths\[0\]: .* got int"),
        (["/nonexistent/m.off"], FileNotFoundError, r"meshes_or_paths\[0\]: mesh file not found"),
    ],
)
def test_mesh_list_errors(meshes_arg, exc, match):
    with pytest.raises(exc, match=match):
        compute_dataset(meshes_arg, progress=False)


def test_single_mesh_object_is_rejected(tetrahedron):
    with pytest.raises(TypeError, match="got a single Mesh: wrap it in a list"):
        compute_dataset(tetrahedron, progress=False)


def test_dask_local_cluster(meshes):
    distributed = pytest.importorskip(
        "distributed",
        reason="dask.distributed is not installed (pip install geodesic-tda[distributed])",
    )
    expected = _reference(meshes)
    with distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        client.wait_for_workers(2)  # both registered before the chunks go out (a loaded machine starts them late)
        got = compute_dataset(meshes, client=client, chunk_size=20, progress=False)
        _assert_same(got, expected)
        # both workers took part: each built and kept graphs
        cached = client.run(lambda: len(parallel._GRAPHS))
        assert len(cached) == 2 and all(n >= 1 for n in cached.values())
        with joblib.parallel_backend("dask"):
            got = compute_dataset(meshes, chunk_size=30, progress=False, essential="finite")
        _assert_same(got, _reference(meshes, essential="finite"))


# ------------------------------------------------------------------------ compute_to_disk
def test_to_disk_round_trip(meshes, tmp_path):
    m = meshes[1]
    store = compute_to_disk(m, tmp_path / "run", chunk_size=50, progress=False, max_pairs=4)
    expected = gt.MeshGraph(m).diagrams(max_pairs=4)
    assert isinstance(store, DiagramStore) and store.complete
    assert len(store) == 4 and store.n_diagrams == m.n_vertices
    assert [len(c) for c in store] == [50, 50, 50, 12]
    _assert_same([store.load()], [expected])
    _assert_same([store[-1]], [expected[150:]])
    assert store.missing() == []
    manifest = json.loads((tmp_path / "run" / "manifest.json").read_text())
    assert manifest["options"] == {"essential": "inf", "min_persistence": 0.0, "max_pairs": 4}
    assert "4 chunks, complete" in repr(store)


class _Interrupt(Exception):
    pass


def test_to_disk_resumes_after_interruption(meshes, tmp_path, monkeypatch):
    m = meshes[1]
    calls = []
    fail_at = [3]
    original = gt.MeshGraph.diagrams

    def flaky(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == fail_at[0]:
            raise _Interrupt("power cut")
        return original(self, *args, **kwargs)

    monkeypatch.setattr(gt.MeshGraph, "diagrams", flaky)
    with pytest.raises(_Interrupt):
        compute_to_disk(m, tmp_path, chunk_size=40, progress=False)
    store = DiagramStore(tmp_path)
    assert not store.complete and store.missing() == [2, 3, 4]
    with pytest.raises(FileNotFoundError, match="chunk 2 .* is missing.*resume"):
        store[2]
    assert not list(tmp_path.glob("*.tmp"))  # no partial file left behind
    # a corrupt chunk is recomputed too, not trusted
    (tmp_path / "chunk_000001.npz").write_bytes(b"garbage")
    calls.clear()
    fail_at[0] = None
    store = compute_to_disk(m, tmp_path, chunk_size=40, progress=False)
    assert len(calls) == 4  # chunks 1 (corrupt), 2, 3, 4; chunk 0 was kept
    assert store.complete
    monkeypatch.setattr(gt.MeshGraph, "diagrams", original)
    _assert_same([store.load()], [gt.MeshGraph(m).diagrams()])


def test_to_disk_in_sessions(meshes, tmp_path):
    m = meshes[1]
    sizes = []
    for _ in range(10):
        store = compute_to_disk(m, tmp_path, chunk_size=30, progress=False, max_chunks=2)
        sizes.append(len(store.missing()))
        if store.complete:
            break
    assert sizes == [4, 2, 0] and store.complete
    _assert_same([store.load()], [gt.MeshGraph(m).diagrams()])
    with pytest.raises(ValueError, match="max_chunks must be >= 1"):
        compute_to_disk(m, tmp_path, chunk_size=30, progress=False, max_chunks=0)


def test_to_disk_refuses_another_run(meshes, tmp_path):
    compute_to_disk(meshes[0], tmp_path, chunk_size=10, progress=False)
    with pytest.raises(ValueError, match="another mesh or other parameters.*overwrite=True"):
        compute_to_disk(meshes[0], tmp_path, chunk_size=10, progress=False, essential="drop")
    store = compute_to_disk(meshes[0], tmp_path, chunk_size=20, progress=False, overwrite=True)
    assert len(store) == 3 and sorted(p.name for p in tmp_path.glob("chunk_*")) == [
        "chunk_000000.npz", "chunk_000001.npz", "chunk_000002.npz"]
    _assert_same([store.load()], _reference(meshes[:1]))


def test_store_rejects_chunk_of_another_run(meshes, tmp_path):
    compute_to_disk(meshes[0], tmp_path / "a", chunk_size=10, progress=False)
    compute_to_disk(meshes[2], tmp_path / "b", chunk_size=10, progress=False)
    (tmp_path / "a" / "chunk_000001.npz").write_bytes((tmp_path / "b" / "chunk_000001.npz").read_bytes())
    store = DiagramStore(tmp_path / "a")
    with pytest.raises(ValueError, match="belongs to another run"):
        store[1]
    assert store.missing() == [1]


def test_store_errors(tmp_path, tetrahedron):
    with pytest.raises(FileNotFoundError, match="no manifest.json .* not a directory written by"):
        DiagramStore(tmp_path)
    (tmp_path / "manifest.json").write_text('{"format": "something else"}')
    with pytest.raises(ValueError, match="not a geodesic_tda DiagramStore manifest"):
        DiagramStore(tmp_path)
    (tmp_path / "manifest.json").write_text("{not json")
    with pytest.raises(ValueError, match="not a readable manifest"):
        DiagramStore(tmp_path)
    with pytest.raises(ValueError, match="not a readable manifest"):
        compute_to_disk(tetrahedron, tmp_path, progress=False)
    store = compute_to_disk(tetrahedron, tmp_path, progress=False, overwrite=True)
    with pytest.raises(IndexError, match="chunk index 5 out of range for a store of 1 chunks"):
        store[5]
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ValueError, match="exists and is not a directory"):
        compute_to_disk(tetrahedron, f, progress=False)
    with pytest.raises(TypeError, match="out_dir must be a path, got int"):
        compute_to_disk(tetrahedron, 3, progress=False)
    with pytest.raises(TypeError, match="overwrite must be True or False"):
        compute_to_disk(tetrahedron, tmp_path, progress=False, overwrite=1)
    with pytest.raises(TypeError, match="unknown diagram option"):
        compute_to_disk(tetrahedron, tmp_path, progress=False, n_job=2)
