"""The on-disk cache: keys, hits, and entries that must not be trusted.

Computations are counted by wrapping ``parallel._compute_chunk`` (the one
function every chunk goes through); results are compared with the serial
engine, ``MeshGraph(mesh).diagrams(...)``.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import geodesic_tda as gt
from geodesic_tda import cache as cache_mod
from geodesic_tda import parallel
from geodesic_tda.cache import DiagramCache, cache_key, mesh_hash
from geodesic_tda.diagrams import DiagramSet
from geodesic_tda.parallel import compute_dataset
from geodesic_tda.vectorize import BettiCurve


@pytest.fixture(scope="module")
def meshes():
    return [gt.as_mesh(trimesh.creation.icosphere(subdivisions=1)),
            gt.as_mesh(trimesh.creation.capsule(height=1.0, radius=0.5, count=[6, 6]))]


@pytest.fixture
def counter(monkeypatch):
    """Counts chunk computations (serial path: same process)."""
    calls = []
    original = parallel._compute_chunk

    def counted(data, basepoints, options, n_threads):
        calls.append(basepoints.size)
        return original(data, basepoints, options, n_threads)

    monkeypatch.setattr(parallel, "_compute_chunk", counted)
    return calls


def _entries(directory, kind="diagrams"):
    return sorted(directory.glob(f"*.{kind}.npz"))


def _same(a, b):
    return all(x == y for x, y in zip(a, b)) and len(a) == len(b)


# ------------------------------------------------------------------------------- keys
def test_mesh_hash_is_content_not_dtype():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    f = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
    h = mesh_hash(v, f)
    assert h == mesh_hash(v.astype(np.float32), f.astype(np.int32))
    assert len(h) == 64
    w = v.astype(float)
    w[3, 2] = np.nextafter(1.0, 2.0)  # one ulp
    assert mesh_hash(w, f) != h
    assert mesh_hash(v, f[::-1]) != h  # face order is content (labels refer to it)
    # shapes are hashed: the same bytes split differently are another mesh
    assert mesh_hash(np.zeros((2, 3)), np.zeros((2, 3), int)) != mesh_hash(
        np.zeros((4, 3)), np.zeros((0, 3), int))


def test_cache_key_depends_on_kind_params_and_version(monkeypatch):
    k = cache_key("diagrams", "a" * 64, {"x": 1, "y": [1, 2]})
    assert k == cache_key("diagrams", "a" * 64, {"y": [1, 2], "x": 1})
    assert k != cache_key("features", "a" * 64, {"x": 1, "y": [1, 2]})
    assert k != cache_key("diagrams", "b" * 64, {"x": 1, "y": [1, 2]})
    assert k != cache_key("diagrams", "a" * 64, {"x": 2, "y": [1, 2]})
    monkeypatch.setattr(cache_mod, "library_version", lambda: "99.0")
    assert k != cache_key("diagrams", "a" * 64, {"x": 1, "y": [1, 2]})


# ------------------------------------------------------------------------------- hits
def test_rerun_hits_cache(meshes, tmp_path, counter):
    expected = [gt.MeshGraph(m).diagrams() for m in meshes]
    first = compute_dataset(meshes, cache_dir=tmp_path, chunk_size=10, progress=False)
    assert sum(counter) == sum(m.n_vertices for m in meshes)
    assert len(_entries(tmp_path)) == 2
    assert _same(first, expected)
    counter.clear()
    second = compute_dataset(meshes, cache_dir=tmp_path, chunk_size=25, n_jobs=2, progress=False)
    assert counter == []  # nothing recomputed, whatever the chunking
    assert _same(second, expected)
    assert second[0].metadata == expected[0].metadata  # the internal key is not exposed
    # a new mesh in the list: only it is computed
    third = compute_dataset([meshes[1], gt.Mesh(meshes[0].vertices * 2, meshes[0].faces)],
                            cache_dir=tmp_path, progress=False)
    assert sum(counter) == meshes[0].n_vertices
    assert third[0] == expected[1]


@pytest.mark.parametrize(
    "first, second",
    [
        ({"essential": "inf"}, {"essential": "drop"}),
        ({}, {"min_persistence": 0.05}),
        ({}, {"max_pairs": 2}),
        ({}, {"basepoints": [[0, 1, 2], None]}),
        ({"basepoints": [[0, 1, 2], None]}, {"basepoints": [[2, 1, 0], None]}),
    ],
)
def test_other_parameters_are_not_reused(meshes, tmp_path, counter, first, second):
    compute_dataset(meshes, cache_dir=tmp_path, progress=False, **first)
    counter.clear()
    got = compute_dataset(meshes, cache_dir=tmp_path, progress=False, **second)
    assert counter, "an entry computed with other parameters was reused"
    opts = dict(second)
    bps = opts.pop("basepoints", [None, None])
    expected = [gt.MeshGraph(m).diagrams(b, **opts) for m, b in zip(meshes, bps)]
    assert _same(got, expected)


@pytest.mark.parametrize(
    "damage",
    [
        lambda p: p.write_bytes(b"not a zip file"),
        lambda p: p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 2]),  # truncated
        lambda p: p.write_bytes(p.read_bytes()[:-30] + bytes(30)),  # damaged zip directory
        lambda p: np.savez(str(p), pairs=np.zeros((1, 2))),  # a foreign npz
        lambda p: DiagramSet.from_list([np.array([[-1.0, np.inf]])]).save(p),  # ours, no key
    ],
    ids=["garbage", "truncated", "damaged", "foreign-npz", "keyless"],
)
def test_corrupt_or_foreign_entry_is_recomputed(meshes, tmp_path, counter, damage):
    compute_dataset(meshes[:1], cache_dir=tmp_path, progress=False)
    [entry] = _entries(tmp_path)
    damage(entry)
    counter.clear()
    got = compute_dataset(meshes[:1], cache_dir=tmp_path, progress=False)
    assert sum(counter) == meshes[0].n_vertices
    assert got[0] == gt.MeshGraph(meshes[0]).diagrams()
    # and the entry was rewritten: the next run trusts it again
    counter.clear()
    compute_dataset(meshes[:1], cache_dir=tmp_path, progress=False)
    assert counter == []


def test_entry_of_other_parameters_under_this_name_is_not_trusted(meshes, tmp_path, counter):
    compute_dataset(meshes[:1], cache_dir=tmp_path / "a", progress=False, essential="drop")
    compute_dataset(meshes[:1], cache_dir=tmp_path / "b", progress=False)
    [a], [b] = _entries(tmp_path / "a"), _entries(tmp_path / "b")
    b.write_bytes(a.read_bytes())  # a valid DiagramSet file, but for essential="drop"
    counter.clear()
    got = compute_dataset(meshes[:1], cache_dir=tmp_path / "b", progress=False)
    assert counter, "the key stored inside the entry was not checked"
    assert got[0] == gt.MeshGraph(meshes[0]).diagrams()


class _DiskFull(Exception):
    pass


def test_interrupted_write_leaves_no_entry(meshes, tmp_path, counter, monkeypatch):
    real_savez = np.savez

    def failing_savez(fh, **arrays):
        fh.write(b"PK\x03\x04 partial")  # half a zip...
        raise _DiskFull("no space left on device")

    monkeypatch.setattr(np, "savez", failing_savez)
    with pytest.raises(_DiskFull):
        compute_dataset(meshes[:1], cache_dir=tmp_path, progress=False)
    assert list(tmp_path.iterdir()) == []  # neither an entry nor a temporary file
    monkeypatch.setattr(np, "savez", real_savez)
    counter.clear()
    got = compute_dataset(meshes[:1], cache_dir=tmp_path, progress=False)
    assert counter and len(_entries(tmp_path)) == 1
    assert got[0] == gt.MeshGraph(meshes[0]).diagrams()


# --------------------------------------------------------------------------- features
def test_features_are_cached_and_checked(meshes, tmp_path, counter, monkeypatch):
    vec = BettiCurve(resolution=8)
    first = compute_dataset(meshes, cache_dir=tmp_path, vectorizer=vec, progress=False)
    assert len(_entries(tmp_path, "features")) == 2
    transforms = []
    original = BettiCurve.transform

    def counted(self, X):
        transforms.append(len(X))
        return original(self, X)

    monkeypatch.setattr(BettiCurve, "transform", counted)
    counter.clear()
    second = compute_dataset(meshes, cache_dir=tmp_path, vectorizer=vec, progress=False)
    assert counter == [] and transforms == []
    for a, b in zip(first.features, second.features):
        np.testing.assert_array_equal(a, b)
    # a corrupt feature file is recomputed
    _entries(tmp_path, "features")[0].write_bytes(b"junk")
    third = compute_dataset(meshes, cache_dir=tmp_path, vectorizer=vec, progress=False)
    assert len(transforms) == 1 and counter == []
    for a, b in zip(first.features, third.features):
        np.testing.assert_array_equal(a, b)
    # another vectorizer: other features
    fourth = compute_dataset(meshes, cache_dir=tmp_path, vectorizer=BettiCurve(resolution=5),
                             progress=False)
    assert fourth.features[0].shape[1] == 5 and len(transforms) == 3


def test_cache_dir_errors(tmp_path, meshes):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ValueError, match="cache_dir .* exists and is not a directory"):
        compute_dataset(meshes, cache_dir=f, progress=False)
    with pytest.raises(TypeError, match="cache_dir must be a path, got int"):
        DiagramCache(3)
    c = DiagramCache(tmp_path / "new" / "nested")
    assert c.load_diagrams("0" * 64) is None and c.misses == 1
    assert c.load_features("0" * 64) is None and c.misses == 2
