"""The fast-marching metric (``MeshGraph(..., metric="fmm")``) against independent references.

* exact geodesics: pygeodesic (the MMP algorithm) on small meshes;
* analytic surfaces: the great-circle distance on a sphere (first-order
  convergence with resolution), the Euclidean distance on a flat irregular
  triangulation (the virtual-source update is exact there, up to the
  geometry kept in single precision, but on slivers);
* diagrams: a ``gudhi.SimplexTree`` lower-star filtration of the fmm values;
* properties: never above the edge-path distance; bit-identical for every
  thread count, vertex order, face order and orientation; profiles read off
  the same runs; pickling, parallel.compute_dataset and the CLI keep the metric.
"""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest
import trimesh
from hypothesis import given
from hypothesis import strategies as st
from reference import assert_same_diagram, gudhi_diagram
from scipy.spatial import Delaunay
from strategies import meshes, permute_vertices

import geodesic_tda as gt
from geodesic_tda.parallel import compute_dataset, compute_to_disk


def graph_of(v, f, **kwargs) -> gt.MeshGraph:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gt.SeveralComponentsWarning)
        return gt.MeshGraph(v, f, **kwargs)


def bitwise_equal(a: gt.DiagramSet, b: gt.DiagramSet) -> bool:
    return (
        np.array_equal(a.pairs, b.pairs)
        and np.array_equal(a.offsets, b.offsets)
        and np.array_equal(np.signbit(a.pairs), np.signbit(b.pairs))
    )


def jittered_sphere(subdivisions: int, seed: int = 0, jitter: float = 0.25):
    """An icosphere with its vertices moved by up to ``jitter`` of an edge, back on the
    unit sphere: irregular triangles (some obtuse)."""
    ico = trimesh.creation.icosphere(subdivisions=subdivisions)
    v = np.array(ico.vertices, dtype=np.float64)
    f = np.asarray(ico.faces, dtype=np.int64)
    h = np.mean(np.linalg.norm(v[f[:, 0]] - v[f[:, 1]], axis=1))
    v += jitter * h * np.random.default_rng(seed).uniform(-1, 1, v.shape)
    return v / np.linalg.norm(v, axis=1, keepdims=True), f


def flat_irregular(n: int, seed: int = 0, jitter: float = 0.3):
    """The Delaunay triangulation of an n x n grid over the unit square, interior points
    moved by up to ``jitter`` of a cell."""
    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    p = np.c_[x.ravel(), y.ravel()]
    inner = ((p > 0) & (p < 1)).all(axis=1)
    p[inner] += np.random.default_rng(seed).uniform(-jitter, jitter, (inner.sum(), 2)) / (n - 1)
    return np.c_[p, np.zeros(len(p))], Delaunay(p).simplices.astype(np.int64)


def relative_errors(d, exact, floor=1e-9):
    m = exact > floor
    return np.abs(d[m] - exact[m]) / exact[m]


# -- references ------------------------------------------------------------------------
@pytest.mark.parametrize("seed", [0, 1])
def test_close_to_exact_geodesics(seed):
    geodesic = pytest.importorskip("pygeodesic.geodesic")
    v, f = jittered_sphere(3, seed=seed)
    v = v * np.array([1.0, 0.8, 1.3])  # an ellipsoid: curvature varies
    sources = np.random.default_rng(seed).choice(len(v), 3, replace=False)
    mmp = geodesic.PyGeodesicAlgorithmExact(v, f)
    exact = np.array([mmp.geodesicDistances(np.array([s]), None)[0] for s in sources])
    fmm = gt.MeshGraph(v, f, metric="fmm").distances(sources)
    edges = gt.MeshGraph(v, f).distances(sources)
    r_fmm, r_graph = relative_errors(fmm, exact), relative_errors(edges, exact)
    assert np.median(r_fmm) < 0.01 and np.percentile(r_fmm, 95) < 0.03, (np.median(r_fmm), np.percentile(r_fmm, 95))
    assert np.median(r_fmm) < np.median(r_graph) / 3


def test_flat_irregular_mesh_is_euclidean():
    v, f = flat_irregular(25)
    sources = [0, 312, 600]
    d = gt.MeshGraph(v, f, metric="fmm").distances(sources)
    exact = np.linalg.norm(v[sources][:, None, :] - v[None], axis=2)
    r = relative_errors(d, exact)
    assert np.median(r) < 1e-6  # exact but for the single-precision geometry
    assert r.max() < 0.02  # slivers: an update that cannot be causal falls back to an edge
    assert np.all(d <= gt.MeshGraph(v, f).distances(sources) + 0.0)


def test_sphere_converges_at_first_order():
    errors = []
    for k in (2, 3, 4):
        v, f = jittered_sphere(k)
        sources = [0, len(v) // 3, len(v) // 2]
        d = gt.MeshGraph(v, f, metric="fmm").distances(sources)
        exact = np.arccos(np.clip(v[sources] @ v.T, -1.0, 1.0))
        errors.append(np.mean(np.abs(d - exact)))
    # the edge length halves at each level: so does a first-order error
    ratios = np.array(errors[1:]) / np.array(errors[:-1])
    assert np.all(ratios < 0.7), (errors, ratios)
    assert errors[-1] < 0.01


@given(meshes())
def test_diagrams_match_gudhi_on_the_fmm_values(mesh):
    v, f = mesh
    g = graph_of(v, f, metric="fmm")
    d = g.distances()
    dgms = g.diagrams()
    for x in range(len(v)):
        assert_same_diagram(dgms[x], gudhi_diagram(g.edges, d[x]), atol=0.0, what=f"basepoint {x}")


@given(meshes())
def test_never_above_edge_paths_and_reaches_the_same_vertices(mesh):
    v, f = mesh
    d = graph_of(v, f, metric="fmm").distances()
    e = graph_of(v, f).distances()
    assert np.array_equal(np.isfinite(d), np.isfinite(e))
    assert np.all(d[np.isfinite(e)] <= e[np.isfinite(e)])
    assert np.all(np.diag(d) == 0.0) and np.all(d >= 0.0)


@given(meshes(), st.sampled_from([None, "area"]))
def test_profiles_read_off_the_fmm_runs(mesh, weights):
    v, f = mesh
    g = graph_of(v, f, metric="fmm")
    levels = [0.0, 0.3, 0.5, 1.0]
    if weights is None:
        d = g.distances()
        expected = [np.r_[np.quantile(row[np.isfinite(row)], levels), row[np.isfinite(row)].mean()] for row in d]
        np.testing.assert_allclose(g.distance_profile(levels=levels), expected, rtol=1e-12, atol=1e-15)
    comp = g.components
    areas_ok = all(g.mesh.vertex_areas()[comp == c].sum() > 0 for c in np.unique(comp))
    if weights == "area" and not areas_ok:
        return
    ds, profiles = g.diagrams_and_profiles(levels=levels, weights=weights)
    assert bitwise_equal(ds, g.diagrams())
    assert np.array_equal(profiles, g.distance_profile(levels=levels, weights=weights))


# -- determinism ---------------------------------------------------------------------------
@given(meshes())
def test_thread_count_changes_no_bit(mesh):
    v, f = mesh
    g = graph_of(v, f, metric="fmm")
    one = g.diagrams(n_threads=1)
    for n in (2, 4, None):
        assert bitwise_equal(g.diagrams(n_threads=n), one), f"n_threads={n}"
    assert np.array_equal(g.distances(n_threads=3), g.distances(n_threads=1))


@given(meshes(), st.integers(0, 2**32 - 1))
def test_vertex_face_and_corner_order_change_no_bit(mesh, seed):
    v, f = mesh
    rng = np.random.default_rng(seed)
    perm = rng.permutation(len(v))
    v2, f2 = permute_vertices(v, f, perm)  # old vertex perm[i] is new vertex i
    f2 = f2[rng.permutation(len(f2))]
    flip = rng.random(len(f2)) < 0.5
    f2[flip] = f2[flip][:, ::-1]
    f2 = np.roll(f2, rng.integers(3), axis=1)
    g, g2 = graph_of(v, f, metric="fmm"), graph_of(v2, f2, metric="fmm", reorder=bool(seed % 2))
    new = np.argsort(perm)  # old vertex x is new vertex new[x]
    d, d2 = g.distances(), g2.distances()
    assert np.array_equal(d2[np.ix_(new, new)], d)
    a, b = g.diagrams(), g2.diagrams(new)
    assert bitwise_equal(a, b)


def test_larger_mesh_threads_and_orders():
    v, f = jittered_sphere(4, seed=3)
    v = v * np.random.default_rng(3).uniform(0.8, 1.2, (len(v), 1))
    g = gt.MeshGraph(v, f, metric="fmm")
    bp = np.arange(0, len(v), 7)
    one = g.diagrams(bp, n_threads=1)
    assert bitwise_equal(g.diagrams(bp, n_threads=2), one)
    assert bitwise_equal(gt.MeshGraph(v, f, metric="fmm", reorder=False).diagrams(bp), one)
    assert one.metadata["metric"] == "fmm" and "metric" not in gt.MeshGraph(v, f).diagrams([0]).metadata


# -- the metric through the library ----------------------------------------------------
def test_metric_is_a_read_only_property_kept_by_pickling(icosphere):
    g = gt.MeshGraph(icosphere, metric="fmm")
    assert g.metric == "fmm" and gt.MeshGraph(icosphere).metric == "graph"
    assert "metric='fmm'" in repr(g) and "metric" not in repr(gt.MeshGraph(icosphere))
    with pytest.raises(AttributeError):
        g.metric = "graph"
    h = pickle.loads(pickle.dumps(g))
    assert h.metric == "fmm"
    assert np.array_equal(h.distances([0, 5]), g.distances([0, 5]))
    assert not np.array_equal(g.distances([0]), gt.MeshGraph(icosphere).distances([0]))


def test_every_query_uses_the_metric(icosphere):
    g = gt.MeshGraph(icosphere, metric="fmm")
    d = g.distances()
    assert np.array_equal(g.distance_profile(levels=[1.0])[:, 0], d.max(axis=1))
    assert np.array_equal(-g.diagrams(essential="inf").pairs[g.diagrams().offsets[:-1], 0], d.max(axis=1))
    chunks = list(g.iter_diagrams(chunk_size=50))
    assert bitwise_equal(gt.DiagramSet.concatenate(chunks), g.diagrams())
    one_shot = gt.geodesic_diagrams(icosphere.vertices, icosphere.faces, [3, 4], metric="fmm")
    assert bitwise_equal(one_shot, g.diagrams([3, 4]))
    assert gt.persistence.as_graph(g) is g


def test_bad_metric():
    v, f = [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]
    with pytest.raises(ValueError, match=r"metric must be one of 'graph', 'fmm', got 'foo'"):
        gt.MeshGraph(v, f, metric="foo")
    with pytest.raises(ValueError, match=r"metric must be one of 'graph', 'fmm', got 'FMM'"):
        gt.MeshGraph(v, f, metric="FMM")
    for bad in (None, 1, ["fmm"]):
        with pytest.raises(TypeError, match=r"metric must be a string, one of 'graph', 'fmm'; got"):
            gt.MeshGraph(v, f, metric=bad)
    with pytest.raises(TypeError, match="metric must be a string"):
        gt.geodesic_diagrams(v, f, metric=2)
    with pytest.raises(TypeError, match="positional"):
        gt.MeshGraph(v, f, True, "fmm")
    with pytest.raises(ValueError, match="metric must be 'graph' or 'fmm', got 'x'"):
        gt._core.Graph(np.array(v, float), np.array(f), True, "x")


def test_compute_dataset_takes_the_metric(icosphere, tmp_path):
    v, f = icosphere.vertices, icosphere.faces
    fmm = gt.MeshGraph(icosphere, metric="fmm")
    sets = compute_dataset([(v, f), (2 * v, f)], metric="fmm", chunk_size=40, progress=False, n_jobs=2)
    assert bitwise_equal(sets[0], fmm.diagrams())
    assert bitwise_equal(sets[1], gt.MeshGraph(2 * v, f, metric="fmm").diagrams())
    # a graph keeps its metric; the others take the option's, or "graph"
    mixed = compute_dataset([fmm, (v, f)], chunk_size=64, progress=False)
    assert bitwise_equal(mixed[0], fmm.diagrams())
    assert bitwise_equal(mixed[1], gt.MeshGraph(icosphere).diagrams())
    # cached apart: a graph-metric run does not read the fmm one
    cache = tmp_path / "cache"
    first = compute_dataset([(v, f)], metric="fmm", cache_dir=cache, progress=False)[0]
    plain = compute_dataset([(v, f)], cache_dir=cache, progress=False)[0]
    assert bitwise_equal(first, fmm.diagrams()) and bitwise_equal(plain, gt.MeshGraph(icosphere).diagrams())
    assert bitwise_equal(compute_dataset([(v, f)], metric="fmm", cache_dir=cache, progress=False)[0], first)
    store = compute_to_disk((v, f), tmp_path / "store", metric="fmm", chunk_size=100, progress=False)
    assert bitwise_equal(store.load(), fmm.diagrams()) and store.manifest["options"]["metric"] == "fmm"
    assert bitwise_equal(compute_to_disk(fmm, tmp_path / "store2", progress=False).load(), fmm.diagrams())


def test_compute_dataset_bad_metric(icosphere, tmp_path):
    v, f = icosphere.vertices, icosphere.faces
    with pytest.raises(ValueError, match=r"metric must be one of 'graph', 'fmm', got 'geodesic'"):
        compute_dataset([(v, f)], metric="geodesic", progress=False)
    with pytest.raises(TypeError, match="metric must be a string"):
        compute_dataset([(v, f)], metric=0, progress=False)
    fmm = gt.MeshGraph(icosphere, metric="fmm")
    with pytest.raises(ValueError, match=r"meshes_or_paths\[1\] is a MeshGraph with metric='fmm' but metric='graph'"):
        compute_dataset([(v, f), fmm], metric="graph", progress=False)
    with pytest.raises(ValueError, match=r"mesh is a MeshGraph with metric='fmm' but metric='graph'"):
        compute_to_disk(fmm, tmp_path / "s", metric="graph", progress=False)


def test_cli_diagrams_metric(capsys, icosphere, tmp_path):
    from geodesic_tda.cli import main

    path = tmp_path / "ico.off"
    icosphere.export(path)
    out = tmp_path / "d.npz"
    assert main(["diagrams", str(path), "--metric", "fmm", "-q", "-o", str(out)]) == 0
    loaded = gt.DiagramSet.load(out)
    expected = gt.MeshGraph(gt.load_mesh(path), metric="fmm").diagrams()
    assert bitwise_equal(loaded, expected) and loaded.metadata["metric"] == "fmm"
    capsys.readouterr()
    assert main(["diagrams", str(path), "--metric", "heat", "-o", str(out)]) == 2
    assert "argument --metric: invalid choice: 'heat'" in capsys.readouterr().err
