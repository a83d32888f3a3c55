"""The engine (MeshGraph, geodesic_diagrams) against independent references.

* distances: ``scipy.sparse.csgraph.dijkstra`` (to 1e-12);
* diagrams: ``gudhi.SimplexTree`` on the same lower-star filtration (sorted
  pairs to 1e-9), fed both the engine's own distances (the same filtration, so
  the comparison is sharp even on symmetric meshes with distance ties) and
  SciPy's (end to end);
* the GUDHI reference itself is checked against a plain union-find in
  test_diagrams.py.

Properties use hypothesis meshes (strategies.py): random spheres, tori, unions
of components, degenerate and duplicate faces.
"""

from __future__ import annotations

import warnings

import gudhi
import numpy as np
import pytest
import trimesh
from hypothesis import given
from hypothesis import strategies as st
from reference import (
    adjacency,
    assert_same_diagram,
    edge_graph,
    gudhi_diagram,
    reference_distances,
    reference_n_components,
    sort_pairs,
    vertex_areas,
    weighted_profile,
)
from scipy.sparse.csgraph import connected_components
from scipy.spatial.transform import Rotation
from strategies import connected_meshes, meshes, permute_vertices, strip

import geodesic_tda as gt

INF = np.inf
ESSENTIALS = ("inf", "drop", "finite")


def graph_of(vertices, faces, **kwargs) -> gt.MeshGraph:
    """Build a MeshGraph, checking it warns exactly once iff the mesh has several
    components (by SciPy's count)."""
    n_components = reference_n_components(vertices, faces)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        graph = gt.MeshGraph(vertices, faces, **kwargs)
    if n_components > 1:
        assert len(caught) == 1, [str(w.message) for w in caught]
        assert issubclass(caught[0].category, UserWarning)
        assert "component" in str(caught[0].message)
    else:
        assert not caught, [str(w.message) for w in caught]
    return graph


def describe(vertices, faces) -> str:
    return f"mesh with {len(vertices)} vertices, {len(faces)} faces"


# -- tiny meshes, by hand ---------------------------------------------------------------
def test_triangle(triangle):
    g = gt.MeshGraph(triangle)
    assert (g.n_vertices, g.n_edges, g.n_components) == (3, 3, 1)
    assert g.edges.tolist() == [[0, 1], [0, 2], [1, 2]]
    np.testing.assert_allclose(g.edge_lengths, 1.0, atol=1e-15)
    np.testing.assert_allclose(g.distances([0, 2]), [[0, 1, 1], [1, 1, 0]], atol=1e-15)
    dgms = g.diagrams()
    assert len(dgms) == 3 and dgms.basepoints.tolist() == [0, 1, 2]
    for d in dgms:  # the two far vertices are born together and merge at once
        assert_same_diagram(d, [[-1.0, INF]], atol=1e-15)


def test_tetrahedron(tetrahedron):
    g = gt.MeshGraph(tetrahedron)
    a = 2 * np.sqrt(2)
    assert (g.n_vertices, g.n_edges, g.n_components) == (4, 6, 1)
    np.testing.assert_allclose(g.distances(1), [[a, 0, a, a]], rtol=1e-15)
    for d in g.diagrams():
        assert_same_diagram(d, [[-a, INF]], atol=1e-14)


def test_octahedron(octahedron):
    g = gt.MeshGraph(octahedron)
    r2 = np.sqrt(2)
    assert (g.n_vertices, g.n_edges, g.n_components) == (6, 12, 1)
    np.testing.assert_allclose(g.distances([0])[0], [0, 2 * r2, r2, r2, r2, r2], rtol=1e-15)
    for d in g.diagrams():
        assert_same_diagram(d, [[-2 * r2, INF]], atol=1e-14)


def test_bowtie(bowtie):
    g = gt.MeshGraph(bowtie)
    np.testing.assert_allclose(g.distances(0), [[0, 1, 1, 2, 2]], atol=1e-15)
    expected = {"inf": [[-2, INF], [-1, 0]], "drop": [[-1, 0]], "finite": [[-2, 0], [-1, 0]]}
    for essential, pairs in expected.items():
        assert_same_diagram(g.diagrams(0, essential=essential)[0], pairs, atol=1e-15, what=essential)
    # the finite pair has persistence 1: min_persistence=1 drops it (<=), 0.999 keeps it
    assert_same_diagram(g.diagrams(0, min_persistence=1.0)[0], [[-2, INF]], atol=1e-15)
    assert g.diagrams(0, min_persistence=0.999).sizes.tolist() == [2]


def test_degenerate_faces_use_their_distinct_edges(degenerate_mesh, tetrahedron):
    g, t = gt.MeshGraph(degenerate_mesh), gt.MeshGraph(tetrahedron)
    assert (g.n_vertices, g.n_edges, g.n_components) == (4, 6, 1)
    np.testing.assert_array_equal(g.edges, t.edges)
    np.testing.assert_array_equal(g.distances(), t.distances())
    assert g.diagrams() == t.diagrams()


def test_two_components_warn_once(two_tetrahedra):
    with pytest.warns(UserWarning, match="2 connected components") as record:
        g = gt.MeshGraph(two_tetrahedra)
    assert len(record) == 1
    assert isinstance(record[0].message, gt.SeveralComponentsWarning)
    assert (g.n_vertices, g.n_edges, g.n_components) == (8, 12, 2)
    assert g.components.tolist() == [0, 0, 0, 0, 1, 1, 1, 1]
    d = g.distances([1, 6])
    assert np.isinf(d[0, 4:]).all() and np.isfinite(d[0, :4]).all()
    assert np.isinf(d[1, :4]).all() and np.isfinite(d[1, 4:]).all()
    a = 2 * np.sqrt(2)
    for dgm in g.diagrams():  # exactly one essential class per basepoint, not one per component
        assert_same_diagram(dgm, [[-a, INF]], atol=1e-14)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # queries do not warn again
        g.diagrams([0, 5])
        g.distances([0])


def test_unused_vertex_is_its_own_component():
    """A vertex no face uses is an isolated vertex of the edge graph."""
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]]
    with pytest.warns(UserWarning, match="component"):
        g = gt.MeshGraph(v, [[0, 1, 2]])
    assert (g.n_vertices, g.n_edges, g.n_components) == (4, 3, 2)
    assert g.distances(3).tolist() == [[INF, INF, INF, 0.0]]
    assert g.diagrams(3)[0].tolist() == [[0.0, INF]]
    assert g.diagrams(3, essential="drop")[0].shape == (0, 2)
    # closed at 0.0 the class has zero persistence: dropped like any such pair
    assert g.diagrams(3, essential="finite")[0].shape == (0, 2)


def test_accepts_every_mesh_form(icosphere, tmp_path):
    v, f = np.asarray(icosphere.vertices), np.asarray(icosphere.faces)
    reference = gt.MeshGraph(v, f).diagrams([0, 5])
    path = tmp_path / "ico.off"
    icosphere.export(path)
    for form in (icosphere, gt.Mesh(v, f), (v, f), [v.tolist(), f.tolist()]):
        assert gt.MeshGraph(form).diagrams([0, 5]) == reference
    assert gt.MeshGraph(v.astype(np.float32), f.astype(np.int32)).diagrams([0, 5]) == gt.MeshGraph(
        v.astype(np.float32).astype(np.float64), f
    ).diagrams([0, 5])
    assert gt.MeshGraph(np.asfortranarray(v), f[:, ::-1]).diagrams([0, 5]) == reference
    assert gt.MeshGraph(path).n_vertices == len(v)
    assert "162 vertices" in repr(gt.MeshGraph(icosphere))


def test_geodesic_diagrams_is_the_one_shot_form(icosphere):
    v, f = np.asarray(icosphere.vertices), np.asarray(icosphere.faces)
    g = gt.MeshGraph(v, f)
    assert gt.geodesic_diagrams(v, f) == g.diagrams()
    opts = dict(essential="finite", min_persistence=0.01, n_threads=2)
    assert gt.geodesic_diagrams(v, f, basepoints=[3, 1], **opts) == g.diagrams([3, 1], **opts)


def test_basepoint_forms(icosphere):
    g = gt.MeshGraph(icosphere)
    all_ = g.diagrams()
    assert all_.basepoints.tolist() == list(range(162))
    assert g.diagrams(7) == all_.subset([7])
    assert g.diagrams(np.int32(7)) == all_.subset([7])
    assert g.diagrams([7.0, 3.0]) == all_.subset([7, 3])
    assert g.diagrams([5, 5]).basepoints.tolist() == [5, 5]
    assert g.distances().shape == (162, 162)
    np.testing.assert_array_equal(g.distances(7), g.distances([7]))


def test_diagram_set_layout(icosphere):
    dgms = gt.MeshGraph(icosphere).diagrams([4, 0, 9])
    assert isinstance(dgms, gt.DiagramSet)
    assert dgms.pairs.dtype == np.float64 and dgms.pairs.ndim == 2 and dgms.pairs.shape[1] == 2
    assert dgms.offsets.dtype == np.int64 and dgms.offsets[0] == 0 and dgms.offsets[-1] == dgms.n_pairs
    assert dgms.basepoints.tolist() == [4, 0, 9]
    for i in range(3):
        assert np.shares_memory(dgms[i], dgms.pairs)  # a view
        assert dgms[i].shape[1] == 2
    assert [d.shape for d in dgms.to_list()] == [dgms[i].shape for i in range(3)]
    assert dgms.metadata["essential"] == "inf"


# -- against the references, on hypothesis meshes --------------------------------------
@given(meshes())
def test_structure_matches_reference(mesh):
    v, f = mesh
    g = graph_of(v, f)
    edges, lengths = edge_graph(v, f)
    assert g.n_vertices == len(v)
    assert g.edges.dtype == np.int64 and g.edges.shape == (g.n_edges, 2)
    assert (g.edges[:, 0] < g.edges[:, 1]).all()
    order = np.lexsort((g.edges[:, 1], g.edges[:, 0]))
    np.testing.assert_array_equal(g.edges[order], edges)
    np.testing.assert_allclose(g.edge_lengths[order], lengths, rtol=1e-15, atol=0)
    n, labels = connected_components(adjacency(v, f), directed=False)
    assert g.n_components == n
    # same partition as SciPy's labels
    pairs = set(zip(g.components.tolist(), labels.tolist()))
    assert len(pairs) == n


@given(meshes())
def test_distances_match_scipy(mesh):
    v, f = mesh
    g = graph_of(v, f)
    expected = reference_distances(v, f, np.arange(len(v)))
    got = g.distances(None)
    assert got.shape == (len(v), len(v)) and got.dtype == np.float64
    np.testing.assert_array_equal(np.isinf(got), np.isinf(expected))
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12, err_msg=describe(v, f))
    np.testing.assert_array_equal(got[:, :], g.distances(np.arange(len(v))[::-1])[::-1])


@given(meshes(), st.sampled_from([1, 3, 20]))
def test_distance_profile_matches_numpy_quantiles(mesh, n_levels):
    # the definition: numpy's quantiles and mean of the SciPy distances to the reached vertices
    v, f = mesh
    g = graph_of(v, f)
    d = reference_distances(v, f, np.arange(len(v)))
    levels = np.arange(1, n_levels + 1) / n_levels
    got = g.distance_profile(None, n_levels)
    assert got.shape == (len(v), n_levels + 1)
    for x in range(len(v)):
        reached = d[x][np.isfinite(d[x])]
        expected = np.append(np.quantile(reached, levels), reached.mean())
        np.testing.assert_allclose(got[x], expected, rtol=1e-12, atol=1e-12, err_msg=describe(v, f))
    odd = np.array([0.0, 0.37, 0.5, 0.999, 1.0])
    x = len(v) - 1
    reached = d[x][np.isfinite(d[x])]
    np.testing.assert_allclose(g.distance_profile(x, odd)[0, :-1], np.quantile(reached, odd),
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(got, g.distance_profile(None, n_levels, n_threads=1))


@given(meshes(), st.sampled_from([1, 4, 20]), st.integers(0, 2**32 - 1), st.sampled_from([0.0, 0.3]))
def test_weighted_distance_profile_matches_its_definition(mesh, n_levels, seed, zeros):
    v, f = mesh
    g = graph_of(v, f)
    n = len(v)
    rng = np.random.default_rng(seed)
    w = rng.random(n) * (rng.random(n) >= zeros)
    comp = g.components
    w[np.bincount(comp, weights=w)[comp] == 0] = 1.0  # every component weighs something
    d = reference_distances(v, f, np.arange(n))
    levels = np.append(np.arange(1, n_levels + 1) / n_levels, [0.0, 0.37])
    got = g.distance_profile(None, levels, weights=w)
    for x in range(n):
        np.testing.assert_allclose(got[x], weighted_profile(d[x], w, levels), rtol=1e-12, atol=1e-12,
                                   err_msg=describe(v, f))
        if np.lib.NumpyVersion(np.__version__) >= "2.0.0":  # numpy's own weighted quantiles
            r = np.isfinite(d[x])
            np.testing.assert_allclose(got[x, :-1], np.quantile(d[x][r], levels, weights=w[r], method="inverted_cdf"),
                                       rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(got, g.distance_profile(None, levels, weights=w, n_threads=1))
    ds, prof = g.diagrams_and_profiles(np.arange(n)[::-1], levels, weights=w, n_threads=2)
    np.testing.assert_array_equal(prof, got[::-1])
    np.testing.assert_array_equal(ds.pairs, g.diagrams(np.arange(n)[::-1]).pairs)
    np.testing.assert_allclose(g.mesh.vertex_areas(), vertex_areas(v, f), rtol=1e-12, atol=1e-15)


def test_area_weighted_profile_is_the_surface_distribution():
    # a 2 x 1 strip meshed 5 times finer on its left half than on its right: counting vertices,
    # the distances from the left edge look short; counting area they are those of an even mesh
    uneven = gt.MeshGraph(*strip(np.r_[np.linspace(0, 1, 51), np.linspace(1, 2, 11)[1:]]))
    even = gt.MeshGraph(*strip(np.linspace(0, 2, 21)))
    levels = [0.25, 0.5, 0.75]
    a = uneven.distance_profile(5, levels, weights="area")[0]  # vertex 5: (0, 0.5)
    b = even.distance_profile(5, levels, weights="area")[0]
    plain = uneven.distance_profile(5, levels)[0]
    np.testing.assert_allclose(a, b, atol=0.05)  # within half the coarse spacing (0.1)
    np.testing.assert_allclose(even.distance_profile(5, levels)[0], b, atol=0.05)  # an even mesh: both alike
    assert (plain[:3] < a[:3] - 0.15).all()  # two thirds of the vertices lie left of x = 1
    np.testing.assert_allclose(uneven.mesh.vertex_areas().sum(), 2.0)


def test_weighted_profile_errors():
    with pytest.warns(UserWarning, match="component"):
        g = gt.MeshGraph(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]]), np.array([[0, 1, 2]]))
    with pytest.raises(ValueError, match=r"weights must have shape \(4,\), one per vertex, got shape \(3,\)"):
        g.distance_profile(0, weights=[1, 1, 1])
    with pytest.raises(ValueError, match=r"finite and >= 0, got -1.0 at vertex 1"):
        g.distance_profile(0, weights=[1, -1, 1, 1])
    with pytest.raises(ValueError, match=r"finite and >= 0, got nan at vertex 2"):
        g.diagrams_and_profiles(0, weights=[1, 1, np.nan, 1])
    with pytest.raises(ValueError, match="weights must be None, 'area' or an array"):
        g.distance_profile(0, weights="volume")
    with pytest.raises(TypeError, match="weights must be None, 'area' or an array"):
        g.distance_profile(0, weights=object())
    # vertex 3 is in no face: no area, and its profile undefined under "area"
    with pytest.raises(ValueError, match="weights sum to 0 on the connected component of basepoint 3"):
        g.distance_profile([0, 3], weights="area")
    np.testing.assert_allclose(g.distance_profile(0, [0.5], weights="area"), [[1.0, (1 + 1) / 3]])
    np.testing.assert_array_equal(g.mesh.vertex_areas(), [1 / 6, 1 / 6, 1 / 6, 0.0])


@given(meshes(), st.sampled_from(["inf", "drop", "finite"]), st.sampled_from([None, 1, 2]))
def test_diagrams_and_profiles_match_the_separate_calls(mesh, essential, max_pairs):
    v, f = mesh
    g = graph_of(v, f)
    bp = np.arange(len(v))[::-1]
    ds, prof = g.diagrams_and_profiles(bp, 7, essential=essential, max_pairs=max_pairs, n_threads=2)
    alone = g.diagrams(bp, essential=essential, max_pairs=max_pairs, n_threads=1)
    np.testing.assert_array_equal(ds.pairs, alone.pairs)
    np.testing.assert_array_equal(ds.offsets, alone.offsets)
    np.testing.assert_array_equal(ds.basepoints, bp)
    assert ds.metadata == alone.metadata
    np.testing.assert_array_equal(prof, g.distance_profile(bp, 7, n_threads=1))


def test_diagrams_and_profiles_errors():
    g = gt.MeshGraph(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))
    with pytest.raises(ValueError, match=r"levels must lie in \[0, 1\], got -0.5"):
        g.diagrams_and_profiles(0, [-0.5])
    with pytest.raises(ValueError, match="essential"):
        g.diagrams_and_profiles(0, 3, essential="keep")
    with pytest.raises(IndexError, match="basepoints"):
        g.diagrams_and_profiles(3)


def test_distance_profile_errors():
    g = gt.MeshGraph(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))
    with pytest.raises(ValueError, match=r"levels must lie in \[0, 1\], got 1.5"):
        g.distance_profile(0, [0.5, 1.5])
    with pytest.raises(ValueError, match="levels must be a non-empty 1-D"):
        g.distance_profile(0, [])
    with pytest.raises(ValueError, match="levels must be a non-empty 1-D"):
        g.distance_profile(0, [[0.5]])
    with pytest.raises(ValueError, match="levels must be >= 1, got 0"):
        g.distance_profile(0, 0)
    with pytest.raises(TypeError, match="levels must be an int or a sequence of numbers"):
        g.distance_profile(0, "half")
    with pytest.raises(ValueError, match=r"levels must lie in \[0, 1\], got nan"):
        g.distance_profile(0, [np.nan])
    with pytest.raises(IndexError, match="basepoints"):
        g.distance_profile(3)


@given(meshes(), st.sampled_from([0.0, 0.0, 0.01, 0.2]))
def test_diagrams_match_gudhi(mesh, min_persistence):
    v, f = mesh
    g = graph_of(v, f)
    edges, _ = edge_graph(v, f)
    own = g.distances(None)
    scipy_d = reference_distances(v, f, np.arange(len(v)))
    for essential in ESSENTIALS:
        dgms = g.diagrams(None, essential=essential, min_persistence=min_persistence)
        assert len(dgms) == len(v)
        for x in range(len(v)):
            what = f"{describe(v, f)}, basepoint {x}, essential={essential}, min_persistence={min_persistence}"
            same_filtration = gudhi_diagram(edges, own[x], essential, min_persistence)
            assert_same_diagram(dgms[x], same_filtration, atol=1e-9, what=what)
            if essential == "inf":  # end to end: SciPy distances, GUDHI persistence
                end_to_end = gudhi_diagram(edges, scipy_d[x], essential, min_persistence)
                assert_same_diagram(dgms[x], end_to_end, atol=1e-9, what=what)


def test_symmetric_mesh_matches_gudhi(icosphere):
    """The icosphere has many exact distance ties: compare on the same filtration."""
    v, f = np.asarray(icosphere.vertices), np.asarray(icosphere.faces)
    g = gt.MeshGraph(icosphere)
    edges, _ = edge_graph(v, f)
    own = g.distances()
    np.testing.assert_allclose(own, reference_distances(v, f, np.arange(len(v))), rtol=1e-12, atol=1e-12)
    dgms = g.diagrams()
    for x in range(len(v)):
        assert_same_diagram(dgms[x], gudhi_diagram(edges, own[x]), atol=1e-9, what=f"basepoint {x}")


def test_sample_meshes_match_references(psb_mesh):
    v, f = psb_mesh.vertices, psb_mesh.faces
    g = graph_of(v, f)
    edges, _ = edge_graph(v, f)
    rng = np.random.default_rng(0)
    bp = np.unique(np.concatenate([[0, len(v) // 2, len(v) - 1], rng.choice(len(v), 3, replace=False)]))
    own = g.distances(bp)
    expected = reference_distances(v, f, bp)
    np.testing.assert_allclose(own, expected, rtol=1e-12, atol=1e-12)
    for essential in ESSENTIALS:
        dgms = g.diagrams(bp, essential=essential)
        for i, x in enumerate(bp):
            what = f"{psb_mesh.name}, basepoint {x}, essential={essential}"
            assert_same_diagram(dgms[i], gudhi_diagram(edges, own[i], essential), atol=1e-9, what=what)
            assert_same_diagram(dgms[i], gudhi_diagram(edges, expected[i], essential), atol=1e-9, what=what)


def test_sample_mesh_all_basepoints_invariants(psb_mesh):
    g = graph_of(psb_mesh.vertices, psb_mesh.faces)
    dgms = g.diagrams(n_threads=2)
    assert len(dgms) == psb_mesh.n_vertices
    _check_invariants(dgms, g.distances(np.arange(0, psb_mesh.n_vertices, 97)), step=97)


# -- invariants of every diagram --------------------------------------------------------
def _check_invariants(dgms, distances, step=1):
    """One essential class per basepoint, first, born at -max d_x; every finite
    point birth < death <= 0; finite pairs sorted by birth then death."""
    infinite = np.isinf(dgms.pairs[:, 1])
    finite = dgms.pairs[~infinite]
    assert (finite[:, 0] < finite[:, 1]).all()
    assert (finite[:, 1] <= 0).all()
    assert np.isfinite(dgms.pairs[:, 0]).all()
    counts = np.concatenate([[0], np.cumsum(infinite)])[dgms.offsets]
    assert (np.diff(counts) == 1).all(), "not exactly one essential class per basepoint"
    for row, i in enumerate(range(0, len(dgms), step)):
        d = dgms[i]
        assert np.isinf(d[0, 1]), f"basepoint {dgms.basepoints[i]}: the essential class is not first"
        reach = distances[row][np.isfinite(distances[row])]
        assert d[0, 0] == -reach.max(), f"basepoint {dgms.basepoints[i]}: essential birth {d[0, 0]} != -max d_x"
        rest = d[1:]
        assert (np.lexsort((rest[:, 1], rest[:, 0])) == np.arange(len(rest))).all()


@given(meshes())
def test_invariants(mesh):
    v, f = mesh
    g = graph_of(v, f)
    _check_invariants(g.diagrams(), g.distances())


@given(meshes(), st.sampled_from([0.0, 0.05, 0.3]))
def test_drop_and_finite_variants(mesh, min_persistence):
    v, f = mesh
    g = graph_of(v, f)
    opts = dict(min_persistence=min_persistence)
    full, drop, fin = (g.diagrams(essential=e, **opts) for e in ESSENTIALS)
    for x in range(len(v)):
        d = full[x]
        infinite = np.isinf(d[:, 1])
        np.testing.assert_array_equal(sort_pairs(drop[x]), sort_pairs(d[~infinite]))
        closed = d.copy()
        closed[infinite, 1] = 0.0
        closed = closed[~infinite | (closed[:, 1] - closed[:, 0] > min_persistence)]
        np.testing.assert_array_equal(sort_pairs(fin[x]), sort_pairs(closed))
        assert np.isfinite(fin[x]).all()
    assert drop == full.finite()


@given(meshes(), st.data())
def test_min_persistence_filters(mesh, data):
    v, f = mesh
    g = graph_of(v, f)
    full = g.diagrams()
    persistence = np.diff(full.pairs, axis=1)[:, 0]
    candidates = np.unique(persistence[np.isfinite(persistence)])
    # the threshold is often exactly a pair's persistence: that pair must go (<=)
    mp = data.draw(st.sampled_from(candidates.tolist()) if candidates.size else st.just(0.0))
    filtered = g.diagrams(min_persistence=mp)
    for x in range(len(v)):
        d = full[x]
        keep = np.isinf(d[:, 1]) | (d[:, 1] - d[:, 0] > mp)
        np.testing.assert_array_equal(sort_pairs(filtered[x]), sort_pairs(d[keep]))


@given(meshes(), st.integers(min_value=1, max_value=4))
def test_max_pairs_keeps_the_most_persistent(mesh, max_pairs):
    v, f = mesh
    g = graph_of(v, f)
    full = g.diagrams()
    top = g.diagrams(max_pairs=max_pairs)
    for x in range(len(v)):
        d, t = full[x], top[x]
        assert len(t) == min(max_pairs, len(d))
        assert np.isinf(t[0, 1])  # the essential class counts and is kept first
        expected = np.sort(d[:, 1] - d[:, 0])[::-1][: len(t)]
        np.testing.assert_array_equal(np.sort(t[:, 1] - t[:, 0])[::-1], expected)
        rows = {tuple(r) for r in d.tolist()}
        assert all(tuple(r) in rows for r in t.tolist())


# -- invariance and equivariance ---------------------------------------------------------
def _assert_sets_close(a: gt.DiagramSet, b: gt.DiagramSet, atol, rtol=0.0, what=""):
    assert len(a) == len(b)
    for i in range(len(a)):
        assert_same_diagram(a[i], b[i], atol=atol, rtol=rtol, what=f"{what}, diagram {i}")


@given(meshes(), st.integers(0, 2**32 - 1))
def test_relabelling_vertices_changes_nothing(mesh, seed):
    """Distances are sums along a shortest path, and a relabelled mesh may relax
    edges in another order: compared to 1e-12 rather than bitwise."""
    v, f = mesh
    rng = np.random.default_rng(seed)
    perm = rng.permutation(len(v))
    v2, f2 = permute_vertices(v, f, perm)  # old vertex perm[i] is new vertex i
    g, g2 = graph_of(v, f), graph_of(v2, f2)
    bp_old = rng.choice(len(v), size=min(len(v), 12), replace=False)
    bp_new = np.argsort(perm)[bp_old]
    np.testing.assert_allclose(g2.distances(bp_new)[:, np.argsort(perm)], g.distances(bp_old), rtol=1e-12, atol=1e-12)
    _assert_sets_close(g2.diagrams(bp_new), g.diagrams(bp_old), atol=1e-12, what="relabelled")


@given(meshes(), st.integers(0, 2**32 - 1))
def test_face_order_and_orientation_change_nothing(mesh, seed):
    v, f = mesh
    rng = np.random.default_rng(seed)
    f2 = f[rng.permutation(len(f))]
    flip = rng.random(len(f2)) < 0.5
    f2[flip] = f2[flip][:, ::-1]  # reverse orientation of some faces
    f2 = np.roll(f2, rng.integers(3), axis=1)
    g, g2 = graph_of(v, f), graph_of(v, f2)
    np.testing.assert_array_equal(g.edges, g2.edges)
    np.testing.assert_allclose(g2.distances(), g.distances(), rtol=1e-12, atol=1e-12)
    _assert_sets_close(g2.diagrams(), g.diagrams(), atol=1e-12, what="faces reordered")


@given(meshes())
def test_internal_reordering_changes_nothing(mesh):
    v, f = mesh
    g, g2 = graph_of(v, f), graph_of(v, f, reorder=False)
    np.testing.assert_allclose(g2.distances(), g.distances(), rtol=1e-12, atol=1e-12)
    _assert_sets_close(g2.diagrams(), g.diagrams(), atol=1e-12, what="reorder=False")


@given(meshes(), st.integers(0, 2**32 - 1))
def test_rigid_motion_changes_nothing(mesh, seed):
    v, f = mesh
    rng = np.random.default_rng(seed)
    rotation = Rotation.random(random_state=seed).as_matrix()
    moved = v @ rotation.T + rng.uniform(-100, 100, size=3)
    _assert_sets_close(graph_of(moved, f).diagrams(), graph_of(v, f).diagrams(), atol=1e-9, what="rigid motion")


@given(meshes(), st.floats(min_value=1e-2, max_value=1e2))
def test_scaling_scales_diagrams(mesh, c):
    v, f = mesh
    g, gc = graph_of(v, f), graph_of(c * v, f)
    base, scaled = g.diagrams(), gc.diagrams()
    np.testing.assert_allclose(gc.distances(), c * g.distances(), rtol=1e-9)
    for x in range(len(v)):
        assert_same_diagram(scaled[x], c * base[x], atol=1e-12 * c, rtol=1e-9, what=f"basepoint {x}, c={c}")


# -- determinism -----------------------------------------------------------------------------
def _bitwise_equal(a: gt.DiagramSet, b: gt.DiagramSet) -> bool:
    return (
        np.array_equal(a.pairs, b.pairs)
        and np.array_equal(a.offsets, b.offsets)
        and np.array_equal(a.basepoints, b.basepoints)
        and np.array_equal(np.signbit(a.pairs), np.signbit(b.pairs))
    )


@given(meshes())
def test_thread_count_changes_no_bit(mesh):
    v, f = mesh
    g = graph_of(v, f)
    one = g.diagrams(n_threads=1)
    for n in (2, 4, None, -1):
        assert _bitwise_equal(g.diagrams(n_threads=n), one), f"n_threads={n}"
    assert np.array_equal(g.distances(n_threads=4), g.distances(n_threads=1))


def test_threads_and_runs_on_a_larger_mesh():
    rng = np.random.default_rng(3)
    ico = trimesh.creation.icosphere(subdivisions=3)  # 642 vertices
    v = np.asarray(ico.vertices) * rng.uniform(0.8, 1.2, size=(len(ico.vertices), 1))
    g = gt.MeshGraph(v, ico.faces)
    runs = [g.diagrams(n_threads=n) for n in (1, 2, 4, 2)]
    runs.append(gt.MeshGraph(v, ico.faces).diagrams(n_threads=4))  # a second graph, a second run
    for n, r in zip((2, 4, 2, 4), runs[1:]):
        assert _bitwise_equal(r, runs[0]), f"n_threads={n}"
    bp = rng.choice(len(v), 50, replace=False)
    assert np.array_equal(g.distances(bp, n_threads=1), g.distances(bp, n_threads=4))
    chunks = list(g.iter_diagrams(chunk_size=250, n_threads=2))
    assert [len(c) for c in chunks] == [250, 250, 142]
    assert _bitwise_equal(gt.DiagramSet.concatenate(chunks), runs[0])


# -- stability ------------------------------------------------------------------------------
@given(meshes(), st.integers(0, 2**32 - 1))
def test_stability(mesh, seed):
    """d_B(D_x, D_y) <= ||d_x - d_y||_inf <= d(x, y): the bottleneck distance of the
    finite parts, combined (max) with the gap between essential births."""
    v, f = mesh
    g = graph_of(v, f)
    rng = np.random.default_rng(seed)
    edges = g.edges
    pairs = np.vstack([edges[rng.integers(len(edges), size=10)], rng.integers(len(v), size=(20, 2))])
    dist = g.distances(None)
    dgms = g.diagrams()
    for x, y in pairs:
        if not np.isfinite(dist[x, y]):
            continue  # different components: nothing to bound
        dx, dy = dgms[x], dgms[y]
        fx, fy = dx[np.isfinite(dx[:, 1])], dy[np.isfinite(dy[:, 1])]
        gap = abs(dx[np.isinf(dx[:, 1]), 0][0] - dy[np.isinf(dy[:, 1]), 0][0])
        bottleneck = gudhi.bottleneck_distance(fx, fy)
        assert max(bottleneck, gap) <= dist[x, y] + 1e-9, (
            f"{describe(v, f)}: basepoints {x}, {y}: bottleneck {bottleneck}, gap {gap}, d(x, y) {dist[x, y]}"
        )


# -- components ----------------------------------------------------------------------------
@given(meshes())
def test_each_component_is_its_own_mesh(mesh):
    """A basepoint's diagram depends only on its component: the same as computed on
    that component extracted as a mesh of its own."""
    v, f = mesh
    g = graph_of(v, f)
    labels = g.components
    dgms = g.diagrams()
    for c in np.unique(labels):
        keep = np.flatnonzero(labels == c)
        new_index = np.full(len(v), -1)
        new_index[keep] = np.arange(len(keep))
        sub_faces = new_index[f[np.isin(f[:, 0], keep)]]
        sub = graph_of(v[keep], sub_faces)
        assert sub.n_components == 1
        _assert_sets_close(sub.diagrams(), dgms.subset(keep), atol=1e-12, what=f"component {c}")


@given(connected_meshes())
def test_connected_meshes_do_not_warn(mesh):
    v, f = mesh
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        g = gt.MeshGraph(v, f)
    assert g.n_components == 1


def test_zero_length_edges(icosphere):
    """Vertices at the same position (a zero-length edge, as on a cut seam) are at
    distance 0: SciPy counts explicit zeros as edges, and so must the engine."""
    v = np.asarray(icosphere.vertices).copy()
    f = np.asarray(icosphere.faces)
    edges, _ = edge_graph(v, f)
    v *= np.random.default_rng(5).uniform(0.9, 1.1, size=(len(v), 1))  # break the symmetry
    chosen = edges[:: len(edges) // 7][:7]
    for a, b in chosen:
        v[b] = v[a]
    g = gt.MeshGraph(v, f)
    assert (g.edge_lengths == 0).sum() >= len(chosen) - 1
    own = g.distances()
    np.testing.assert_allclose(own, reference_distances(v, f, np.arange(len(v))), rtol=1e-12, atol=1e-12)
    dgms = g.diagrams()
    for x in range(len(v)):
        assert_same_diagram(dgms[x], gudhi_diagram(edges, own[x]), atol=1e-9, what=f"basepoint {x}")


def test_mesh_without_edges():
    """Only fully degenerate faces: no edge at all, every vertex its own component."""
    with pytest.warns(UserWarning, match="3 connected components"):
        g = gt.MeshGraph([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 0], [2, 2, 2]])
    assert (g.n_vertices, g.n_edges, g.n_components) == (3, 0, 3)
    assert g.edges.shape == (0, 2) and g.edge_lengths.shape == (0,)
    np.testing.assert_array_equal(g.distances(), np.where(np.eye(3) > 0, 0.0, np.inf))
    assert g.diagrams().to_list()[1].tolist() == [[0.0, INF]]
    assert g.diagrams(essential="drop").n_pairs == 0


def test_mesh_graph_pickles_and_rebuilds_identically(icosphere):
    import pickle

    g = gt.MeshGraph(icosphere)
    h = pickle.loads(pickle.dumps(g))
    assert h.n_vertices == g.n_vertices and h.n_edges == g.n_edges
    assert h.diagrams([0, 5, 9]) == g.diagrams([0, 5, 9])


def test_pickling_a_multi_component_graph_warns_only_once():
    import pickle
    import warnings

    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 0, 0], [6, 0, 0], [5, 1, 0]], float)
    f = np.array([[0, 1, 2], [3, 4, 5]])
    with pytest.warns(gt.SeveralComponentsWarning):
        g = gt.MeshGraph(v, f)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        h = pickle.loads(pickle.dumps(g))
    assert h.n_components == 2
