"""Stability: diagram distances against gudhi, the stability bound on random
meshes and perturbations (a theorem: any violation beyond 1e-9 is a bug), closer
basepoints giving closer diagrams (the pictures: tests/plotting/test_stability.py; the
command: tests/cli/test_stability.py)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import bottleneck_reference, edge_graph, gudhi_diagram, reference_distances
from strategies import bumpy_sphere, sphere_meshes, torus_meshes

import geodesic_tda as gt
from geodesic_tda.stability import (
    StabilityReport,
    basepoint_pairs,
    diagram_distance,
    nearby_basepoints,
    nearby_shapes,
    perturb_vertices,
)

gudhi = pytest.importorskip("gudhi")
TOL = 1e-9


def random_diagram(rng, n_essential=1, p=None):
    p = int(rng.integers(0, 9)) if p is None else p
    b = -rng.uniform(0.1, 3.0, size=p)
    d = b + rng.uniform(0.0, 1.0, size=p) * (-b)
    ess = np.column_stack([-rng.uniform(1.0, 4.0, size=n_essential), np.full(n_essential, np.inf)])
    return np.vstack([ess, np.column_stack([b, d])])


# -- distances ----------------------------------------------------------------------------


def test_bottleneck_matches_the_definition_with_essential_classes():
    # reference: tests/reference.py (Hungarian assignment); gudhi 3.13's bottleneck_distance
    # returned wrong values on such small diagrams, so it is not the reference here
    rng = np.random.default_rng(0)
    for _ in range(40):
        k = int(rng.integers(0, 3))
        a, b = random_diagram(rng, k), random_diagram(rng, k)
        assert diagram_distance(a, b) == pytest.approx(bottleneck_reference(a, b), rel=1e-12, abs=1e-15)
    a, b = random_diagram(rng, 1), random_diagram(rng, 2)
    assert diagram_distance(a, b) == np.inf == gudhi.bottleneck_distance(a, b)


@pytest.mark.parametrize("order, internal_p", [(1.0, np.inf), (2.0, 2.0), (1.5, 1.0)])
def test_wasserstein_matches_gudhi_with_essential_classes(order, internal_p):
    pytest.importorskip("ot")
    from gudhi.wasserstein import wasserstein_distance

    rng = np.random.default_rng(1)
    for _ in range(20):
        k = int(rng.integers(0, 3))
        a, b = random_diagram(rng, k), random_diagram(rng, k)
        ref = wasserstein_distance(a, b, order=order, internal_p=internal_p, keep_essential_parts=True)
        got = diagram_distance(a, b, "wasserstein", order=order, internal_p=internal_p)
        assert got == pytest.approx(ref, rel=1e-9, abs=1e-12)
    assert diagram_distance(random_diagram(rng, 1), random_diagram(rng, 0), "wasserstein") == np.inf


def test_distance_of_the_essential_part_is_the_sorted_birth_gap():
    a = np.array([[-1.0, np.inf], [-5.0, np.inf]])
    b = np.array([[-4.0, np.inf], [-1.5, np.inf]])
    assert diagram_distance(a, b) == 1.0  # |-5 - -4| and |-1 - -1.5|
    assert diagram_distance(a, b, "wasserstein") == 1.5
    assert diagram_distance(np.empty((0, 2)), []) == 0.0
    assert diagram_distance(np.array([[-1.0, -0.2]]), np.empty((0, 2))) == pytest.approx(0.4)


@pytest.mark.parametrize(
    "args, kwargs, exc, match",
    [
        ((np.zeros((2, 3)), np.zeros((1, 2))), {}, ValueError, "diagram_1 must be an \\(m, 2\\)"),
        ((np.zeros((1, 2)), [[np.nan, 0.0]]), {}, ValueError, "diagram_2 contains NaN"),
        ((np.zeros((1, 2)), [[-np.inf, 0.0]]), {}, ValueError, "infinite birth"),
        ((np.zeros((1, 2)), [[0.0, -np.inf]]), {}, ValueError, "death at -inf"),
        ((np.zeros((1, 2)), "diagram"), {}, TypeError, "diagram_2 must be an \\(m, 2\\)"),
        ((np.zeros((1, 2)), np.zeros((1, 2)), "hausdorff"), {}, ValueError, "metric must be one of"),
        ((np.zeros((1, 2)), np.zeros((1, 2)), "wasserstein"), {"order": 0.5}, ValueError, "order must be"),
        ((np.zeros((1, 2)), np.zeros((1, 2)), "wasserstein"), {"internal_p": 0}, ValueError, "internal_p must be"),
    ],
)
def test_distance_errors(args, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        diagram_distance(*args, **kwargs)


# -- the bound on random meshes ---------------------------------------------------------------


def _check_basepoint_report(rep, vertices, faces):
    assert rep.n_violations == 0, rep.summary()
    assert np.all(rep.distance <= rep.sup_norm + TOL)
    assert np.all(rep.sup_norm <= rep.bound + TOL)
    # the plumbing, against independent references: scipy dijkstra and gudhi
    D = reference_distances(vertices, faces, rep.pairs[:, 0])
    np.testing.assert_allclose(rep.bound, D[np.arange(len(D)), rep.pairs[:, 1]], rtol=1e-12, atol=1e-12)
    edges, _ = edge_graph(vertices, faces)
    for (x, y), dist in list(zip(rep.pairs, rep.distance))[:4]:
        dx, dy = reference_distances(vertices, faces, [x, y])
        ess = rep.metadata["essential"]
        # not gudhi.bottleneck_distance: its e=0 result can depend on the point order
        ref = bottleneck_reference(gudhi_diagram(edges, dx, ess), gudhi_diagram(edges, dy, ess))
        assert dist == pytest.approx(ref, abs=1e-9)


@settings(max_examples=15)
@given(mesh=st.one_of(sphere_meshes(max_vertices=40), torus_meshes(max_grid=7)), seed=st.integers(0, 2**16))
def test_bound_holds_for_neighbours_and_far_pairs(mesh, seed):
    vertices, faces = mesh
    g = gt.MeshGraph(vertices, faces)
    rep = nearby_basepoints(g, n_pairs=15, seed=seed)
    _check_basepoint_report(rep, vertices, faces)
    far = basepoint_pairs(g, 10, at=[0.1, 0.5, 1.0, 3.0], seed=seed)
    for essential in ("inf", "finite", "drop"):
        _check_basepoint_report(nearby_basepoints(g, far, essential=essential), vertices, faces)


@settings(max_examples=15)
@given(
    mesh=sphere_meshes(max_vertices=40),
    noise=st.floats(0.0, 0.5),
    smooth=st.booleans(),
    seed=st.integers(0, 2**16),
)
def test_bound_holds_for_perturbed_shapes(mesh, noise, smooth, seed):
    vertices, faces = mesh
    m = gt.Mesh(vertices, faces)
    other = perturb_vertices(m, noise, seed=seed, smooth=smooth)
    rep = nearby_shapes(m, other, n_basepoints=12, seed=seed)
    assert rep.n_violations == 0, rep.summary()
    assert np.all(rep.distance <= rep.bound + TOL)
    bp = rep.pairs[:, 0]
    D1 = reference_distances(vertices, faces, bp)
    D2 = reference_distances(other.vertices, faces, bp)
    np.testing.assert_allclose(rep.bound, np.abs(D1 - D2).max(axis=1), rtol=1e-12, atol=1e-12)
    if noise == 0.0:
        assert np.all(rep.distance == 0.0)


def _closer_is_closer(mesh):
    g = gt.MeshGraph(mesh)
    far = float(g.distances([0]).max())
    near = nearby_basepoints(g, basepoint_pairs(g, 60, at=[0.02 * far], seed=1))
    mid = nearby_basepoints(g, basepoint_pairs(g, 60, at=[0.15 * far], seed=1))
    away = nearby_basepoints(g, basepoint_pairs(g, 60, at=[0.5 * far], seed=1))
    means = [r.distance.mean() for r in (near, mid, away)]
    assert means[0] < means[1] < means[2], means


def test_closer_basepoints_give_closer_diagrams_on_a_bumpy_sphere():
    _closer_is_closer(bumpy_sphere())


def test_closer_basepoints_give_closer_diagrams_on_sample_meshes(psb_mesh):
    _closer_is_closer(psb_mesh)


# -- pairs, perturbations, inputs --------------------------------------------------------------------


def test_basepoint_pairs():
    m = bumpy_sphere()
    g = gt.MeshGraph(m)
    e = basepoint_pairs(g, 50, seed=0)
    edges = {tuple(x) for x in np.asarray(g.edges)}
    assert e.shape == (50, 2) and all(tuple(p) in edges for p in e)
    assert len({tuple(p) for p in e}) == 50
    assert np.array_equal(e, basepoint_pairs(m, 50, seed=0))
    tiny = gt.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    assert basepoint_pairs(tiny, 10).shape == (3, 2)  # at most every edge
    pairs = basepoint_pairs(g, 20, at=[0.3, 1.0], seed=2)
    D = g.distances(pairs[:, 0])
    got = D[np.arange(20), pairs[:, 1]]
    targets = np.array([0.3, 1.0] * 10)
    best = np.abs(D - targets[:, None]).min(axis=1)
    np.testing.assert_allclose(np.abs(got - targets), best)


def test_pair_and_shape_errors():
    m = bumpy_sphere()
    g = gt.MeshGraph(m)
    with pytest.raises(ValueError, match="at must be a non-empty"):
        basepoint_pairs(g, 5, at=[])
    with pytest.raises(ValueError, match="at must be a non-empty"):
        basepoint_pairs(g, 5, at=[-1.0])
    with pytest.raises(ValueError, match="n_pairs must be >= 1"):
        basepoint_pairs(g, 0)
    with pytest.raises(TypeError, match="seed must be"):
        basepoint_pairs(g, 5, seed="x")
    with pytest.raises(TypeError, match="graph must be a MeshGraph"):
        nearby_basepoints(m, graph=object())
    with pytest.raises(IndexError, match="pairs must hold vertex indices in"):
        nearby_basepoints(g, [[0, g.n_vertices]])
    with pytest.raises(ValueError, match="pairs must have shape"):
        nearby_basepoints(g, [0, 1])
    with pytest.raises(TypeError, match="integer vertex indices"):
        nearby_basepoints(g, [[0.0, 1.0]])
    with pytest.raises(ValueError, match="joins two connected components"):
        two = gt.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 0, 0], [6, 0, 0], [5, 1, 0]],
                      [[0, 1, 2], [3, 4, 5]])
        with pytest.warns(gt.SeveralComponentsWarning):
            g2 = gt.MeshGraph(two)
        nearby_basepoints(g2, [[0, 4]])
    sub = gt.Mesh(m.vertices, m.faces[1:])
    with pytest.raises(ValueError, match="share one triangulation"):
        nearby_shapes(m, sub)
    with pytest.raises(ValueError, match="noise must be a finite number"):
        perturb_vertices(m, -1.0)
    with pytest.raises(TypeError, match="smooth must be True or False"):
        perturb_vertices(m, 0.1, smooth="yes")


def test_perturb_vertices_scale():
    m = bumpy_sphere()
    e, lengths = edge_graph(m.vertices, m.faces)
    for smooth in (False, True):
        p = perturb_vertices(m, 0.2, seed=0, smooth=smooth)
        assert np.array_equal(p.faces, m.faces)
        rms = np.sqrt(np.mean((p.vertices - m.vertices) ** 2))
        assert rms == pytest.approx(0.2 * lengths.mean(), rel=0.1)
    assert np.array_equal(perturb_vertices(m, 0.0).vertices, m.vertices)
    a, b = perturb_vertices(m, 0.1, seed=3), perturb_vertices(m, 0.1, seed=3)
    assert np.array_equal(a.vertices, b.vertices)


def test_report_summary_and_text():
    rep = StabilityReport(
        "basepoints", np.array([[0, 1], [1, 2], [2, 3]]), np.array([0.5, 1.0, 0.0]),
        np.array([1.0, 1.0, 0.0]), np.array([0.8, 1.0, 0.0]),
    )
    s = rep.summary()
    assert s["n_pairs"] == 3 and s["n_violations"] == 0
    assert s["ratio_median"] == 0.75 and s["fraction_tight"] == 0.5  # the 0/0 pair is left out
    assert np.isnan(rep.ratio[2])
    assert "3 pairs" in rep.to_text() and "violated: 0 times" in rep.to_text()
    bad = StabilityReport("shapes", np.array([[0, 0]]), np.array([1.0 + 1e-6]), np.array([1.0]), np.array([1.0]))
    assert bad.n_violations == 1


def test_report_text_says_what_it_means():
    """A distance above the bound by a rounding error is said to be within the tolerance (it
    read as a contradiction: "violated: 0 times (largest distance - bound: 5.41e-16)"); no pair
    with a positive bound gives words, not NaN statistics."""
    pairs, bound = np.array([[0, 1], [1, 2]]), np.array([1.0, 2.0])
    rounding = StabilityReport("basepoints", pairs, bound + [2.0**-50, 0.0], bound, bound)  # 1 + 8.88e-16
    assert rounding.n_violations == 0
    assert ("bound violated: 0 times (largest distance - bound: 8.88e-16, within the floating-point "
            "tolerance of 1e-09 x max(1, bound))") in rounding.to_text()
    below = StabilityReport("basepoints", pairs, bound - 0.1, bound, bound)
    assert "(largest distance - bound: -0.1)" in below.to_text() and "tolerance" not in below.to_text()
    same = StabilityReport("basepoints", np.array([[3, 3], [4, 4]]), np.zeros(2), np.zeros(2), np.zeros(2))
    text = same.to_text()
    assert "nan" not in text.lower() and "d_B / bound: undefined, no pair has a positive bound" in text
    assert np.isnan(same.summary()["sup_norm_over_bound_median"])  # a ratio of no pairs: undefined
    mixed = StabilityReport("basepoints", np.array([[0, 1], [2, 2]]), np.array([0.5, 0.0]),
                            np.array([1.0, 0.0]), np.array([0.8, 0.0]))
    assert mixed.summary()["sup_norm_over_bound_median"] == 0.8  # the pair with bound 0 left out
    assert "(the 1 pair with a positive bound)" in mixed.to_text()


# -- two poses of one body ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def humanoid():
    from geodesic_tda.datasets import make_humanoid

    return make_humanoid(1200, pose="neutral", seed=0)


@pytest.mark.parametrize("pose", ["walk", "sit", {"elbow": 40}])
def test_bound_holds_for_two_poses(humanoid, pose):
    from geodesic_tda.stability import nearby_poses

    rep, other = nearby_poses(humanoid, pose, n_basepoints=10, seed=0)
    assert rep.kind == "shapes" and rep.metadata["reposed_from"] == "neutral"
    assert rep.n_violations == 0, rep.summary()
    assert np.all(rep.distance <= rep.bound + TOL)
    bp = rep.pairs[:, 0]
    D1 = reference_distances(humanoid.vertices, humanoid.faces, bp)
    D2 = reference_distances(other.vertices, other.faces, bp)
    np.testing.assert_allclose(rep.bound, np.abs(D1 - D2).max(axis=1), rtol=1e-12, atol=1e-12)
    # independently: gudhi's diagrams of the SciPy distances obey the bound too
    e = edge_graph(np.asarray(humanoid.vertices), humanoid.faces)[0]
    for i in range(3):
        a, b = gudhi_diagram(e, D1[i]), gudhi_diagram(e, D2[i])
        a, b = a[np.isfinite(a[:, 1])], b[np.isfinite(b[:, 1])]
        assert gudhi.bottleneck_distance(a, b) <= rep.bound[i] + TOL
    # a near-isometry: the bound is small against the diameter
    assert np.all(rep.bound < 0.2 * D1.max(axis=1))


def test_smaller_pose_change_gives_a_smaller_bound(humanoid):
    from geodesic_tda.stability import nearby_poses

    bp = np.arange(0, humanoid.n_vertices, 97)
    small, _ = nearby_poses(humanoid, {"elbow": 25}, bp)
    large, _ = nearby_poses(humanoid, "walk", bp)
    assert small.bound.mean() < large.bound.mean()
    assert small.n_violations == large.n_violations == 0


# -- remeshing through the correspondence ----------------------------------------------------------


def test_subdivided_copy_keeps_the_original_diagram_under_linear_extension():
    """The claim nearby_remesh rests on: -d_x extended linearly to the midpoints
    has, on the subdivided complex, the original diagram (GUDHI on both)."""
    import gudhi
    import trimesh

    from geodesic_tda.stability import _distinct_edges, subdivided_copy

    m = trimesh.creation.icosphere(subdivisions=2)
    rng = np.random.default_rng(3)
    v = m.vertices * (1 + 0.1 * rng.standard_normal((len(m.vertices), 1)))
    sub = subdivided_copy((v, m.faces))
    n = len(v)
    assert sub.n_faces == 4 * len(m.faces) and np.array_equal(sub.vertices[:n], v)
    g, h = gt.MeshGraph(v, m.faces), gt.MeshGraph(sub)
    edges, _ = _distinct_edges(np.asarray(m.faces))
    for x in (0, 7, 33):
        d = g.distances([x])[0]
        f_sub = -np.concatenate([d, 0.5 * (d[edges[:, 0]] + d[edges[:, 1]])])

        def h0(values, graph_edges):
            st = gudhi.SimplexTree()
            for i, val in enumerate(values):
                st.insert([i], float(val))
            for a, b in graph_edges:
                st.insert([int(a), int(b)], float(max(values[a], values[b])))
            st.compute_persistence()
            dg = st.persistence_intervals_in_dimension(0)
            return dg[np.lexsort((dg[:, 1], dg[:, 0]))]

        np.testing.assert_array_equal(h0(-d, g.edges), h0(f_sub, h.edges))


@given(sphere_meshes())
def test_nearby_remesh_bound_holds(mesh):
    from geodesic_tda.stability import nearby_remesh

    rep = nearby_remesh(mesh, n_basepoints=6, seed=0)
    assert rep.n_violations == 0, rep.excess.max()


def test_nearby_remesh_reports_the_correspondence_bound():
    import trimesh

    from geodesic_tda.stability import _distinct_edges, nearby_remesh, subdivided_copy

    m = trimesh.creation.icosphere(subdivisions=2)
    rep = nearby_remesh(m, n_basepoints=8, seed=1)
    assert rep.kind == "remesh" and rep.pairs.shape == (8, 2)
    g, h = gt.MeshGraph(m), gt.MeshGraph(subdivided_copy(m))
    bp = rep.pairs[:, 0]
    d = g.distances(bp)
    edges, _ = _distinct_edges(np.asarray(m.faces))
    extended = np.concatenate([d, 0.5 * (d[:, edges[:, 0]] + d[:, edges[:, 1]])], axis=1)
    np.testing.assert_allclose(rep.bound, np.abs(extended - h.distances(bp)).max(axis=1), rtol=0, atol=1e-12)
    assert rep.n_violations == 0
