"""Label transfer, decimation and prediction on big meshes (geodesic_tda.transfer).

References: transfers against brute-force distance matrices (NumPy for space,
``scipy.sparse.csgraph.dijkstra`` from every seed for the edge graph);
decimation against the definition of a valid mesh and the original's area and
geodesic diameter; ``predict_large`` against the segmenter's own all-vertex
prediction.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse.csgraph as csgraph
from reference import assert_argmax_off_ties
from sklearn.ensemble import ExtraTreesClassifier

import geodesic_tda as gt
from geodesic_tda.datasets import make_humanoid, make_humanoid_dataset
from geodesic_tda.segmentation import VertexSegmenter, mesh_scale
from geodesic_tda.transfer import decimate, geodesic_voronoi, predict_large, transfer_labels


def _grid(n=12, seed=0, jitter=0.2):
    """A jittered n x n grid of triangles (no distance ties)."""
    rng = np.random.default_rng(seed)
    ij = np.array([(i, j) for i in range(n) for j in range(n)], dtype=float)
    v = np.column_stack([ij + rng.uniform(-jitter, jitter, ij.shape), rng.uniform(0, 0.3, len(ij))])
    f = []
    for i in range(n - 1):
        for j in range(n - 1):
            a, b, c, d = i * n + j, i * n + j + 1, (i + 1) * n + j, (i + 1) * n + j + 1
            f += [[a, b, d], [a, d, c]]
    return gt.Mesh(v, f)


@pytest.fixture(scope="module")
def humanoid():
    return make_humanoid(2000, seed=3)


@pytest.fixture(scope="module")
def big(segmenter):
    """A bigger humanoid and the accuracy of signing every vertex."""
    mesh = make_humanoid(3500, seed=8)
    return mesh, float((segmenter.predict(mesh) == mesh.vertex_labels).mean())


@pytest.fixture(scope="module")
def segmenter():
    train = make_humanoid_dataset(3, n_vertices=1500, seed=11)
    return VertexSegmenter(classifier=ExtraTreesClassifier(100, random_state=0), train_size=600,
                           random_state=0, n_jobs=2).fit(train)


# -- transfers -------------------------------------------------------------------------
@pytest.mark.parametrize("method", ["nearest", "geodesic"])
def test_transfer_to_the_same_mesh_is_the_identity(humanoid, method):
    y = humanoid.vertex_labels
    assert np.array_equal(transfer_labels(humanoid, y, humanoid, method=method), y)
    P = np.random.default_rng(0).dirichlet(np.ones(4), size=humanoid.n_vertices)
    assert np.array_equal(transfer_labels(humanoid, P, humanoid, method=method), P)


def test_identity_with_k_neighbours_keeps_coincident_points(humanoid):
    y = humanoid.vertex_labels
    assert np.array_equal(transfer_labels(humanoid, y, humanoid, k=5), y)


@pytest.mark.parametrize("k", [1, 4])
def test_nearest_matches_brute_force(k):
    rng = np.random.default_rng(1)
    target = _grid(10, seed=1)
    src = rng.uniform(0, 9, (40, 3))
    P = rng.dirichlet(np.ones(3), size=40)
    got = transfer_labels(src, P, target, method="nearest", k=k)
    D = np.linalg.norm(target.vertices[:, None, :] - src[None, :, :], axis=2)
    # no near-tie between the k-th and the next neighbour, so both computations of the
    # distances (NumPy's here, the k-d tree's there) pick the same neighbours
    kth = np.sort(D, axis=1)
    assert (kth[:, k] - kth[:, k - 1] > 1e-9 * kth[:, k]).all()
    idx = np.argsort(D, axis=1)[:, :k]
    w = 1.0 / np.take_along_axis(D, idx, axis=1)
    w /= w.sum(axis=1, keepdims=True)
    want = np.einsum("qk,qkc->qc", w, P[idx])
    assert np.allclose(got, want, rtol=0, atol=1e-12)
    labels = rng.integers(0, 5, 40)
    got_labels = transfer_labels(src, labels, target, k=k)
    votes = np.zeros((target.n_vertices, 5))
    np.add.at(votes, (np.repeat(np.arange(target.n_vertices), k), labels[idx].ravel()), w.ravel())
    # the votes are sums of weights in another order than the code's: compared off near-ties
    assert_argmax_off_ties(got_labels, votes, what=f"k={k}")


def test_geodesic_matches_brute_force_dijkstra():
    rng = np.random.default_rng(2)
    target = _grid(12, seed=2)
    seeds = rng.choice(target.n_vertices, 15, replace=False)
    labels = rng.integers(0, 4, 15)
    D = csgraph.dijkstra(gt.MeshGraph(target).to_scipy(), directed=False, indices=seeds)
    nearest, dist = geodesic_voronoi(target, seeds)
    # the engine's and SciPy's sums along the paths may round apart: the nearest seed is
    # compared where no other seed is within 1e-9 (every vertex of this jittered grid)
    assert_argmax_off_ties(nearest, -D.T, what="nearest seed")
    assert np.allclose(dist, D.min(axis=0), rtol=0, atol=1e-12)
    # source points a little off the vertices snap back to them
    src = target.vertices[seeds] + rng.uniform(-0.01, 0.01, (15, 3))
    got = transfer_labels(src, labels, target, method="geodesic")
    assert np.array_equal(got, labels[nearest])  # the labels of the seeds' regions


def test_geodesic_averages_points_snapped_together():
    target = _grid(6, seed=3)
    v0 = target.vertices[0]
    src = np.array([v0, v0 + 0.01, target.vertices[-1]])
    P = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 1.0]])
    got = transfer_labels(src, P, target, method="geodesic")
    assert np.allclose(got[0], [0.5, 0.5]) and np.allclose(got[-1], [0.0, 1.0])


def test_geodesic_differs_from_nearest_across_a_gap():
    # A U-shaped strip: the two arms are close in space, far along the surface.
    n = 20
    top = [[i, 1.0, 0] for i in range(n)] + [[i, 0.0, 0] for i in range(n)]
    v = np.array(top + [[i, 1.0, 0.3] for i in range(n)] + [[i, 0.0, 0.3] for i in range(n)], dtype=float)
    f = []
    for base in (0, 2 * n):
        for i in range(n - 1):
            a, b, c, d = base + i, base + i + 1, base + n + i, base + n + i + 1
            f += [[a, b, d], [a, d, c]]
    # join the arms at the far end (i = n - 1) through a bridge of faces
    f += [[n - 1, 2 * n + n - 1, 3 * n + n - 1], [n - 1, 3 * n + n - 1, 2 * n - 1]]
    mesh = gt.Mesh(v, f)
    # source 0 lies far below the lower arm's free end, source 1 on the upper arm's:
    # in space every vertex is nearer source 1; along the surface the lower arm's
    # first half is nearer the vertex that source 0 snaps to.
    src = np.array([[0, 0.9, -2.0], [0, 0.9, 0.3]])
    near = transfer_labels(src, [0, 1], mesh, method="nearest")
    geo = transfer_labels(src, [0, 1], mesh, method="geodesic")
    x = mesh.vertices[:, 0]
    lower_half = np.flatnonzero((np.arange(4 * n) < 2 * n) & (x < n / 2))
    upper = np.arange(2 * n, 4 * n)
    assert (near == 1).all()
    assert (geo[lower_half] == 0).all() and (geo[upper] == 1).all()


def test_geodesic_falls_back_to_nearest_on_unreached_components():
    a = _grid(4, seed=4)
    v = np.vstack([a.vertices, a.vertices + [100.0, 0, 0]])
    f = np.vstack([a.faces, a.faces + a.n_vertices])
    with pytest.warns(gt.SeveralComponentsWarning):
        g = gt.MeshGraph(v, f)
    src = a.vertices[:2]
    nearest, dist = geodesic_voronoi(g, [0, 1])
    assert (nearest[a.n_vertices:] == -1).all() and np.isinf(dist[a.n_vertices:]).all()
    got = transfer_labels(src, [2, 3], g, method="geodesic")
    want = transfer_labels(src, [2, 3], g, method="nearest")
    assert np.array_equal(got[a.n_vertices:], want[a.n_vertices:])


def test_unknown_labels_are_not_transferred():
    target = _grid(5, seed=5)
    got = transfer_labels(target, np.where(np.arange(25) < 12, -1, 4), target)
    assert (got == 4).all()


# -- decimation ------------------------------------------------------------------------
@pytest.fixture(scope="module")
def small_humanoid():
    return make_humanoid(1000, seed=4)


@pytest.mark.parametrize("backend, ratio", [("fast-simplification", 0.5), ("fast-simplification", 0.1),
                                            ("numpy", 0.25)])
def test_decimation_is_a_valid_mesh_of_the_requested_size(humanoid, small_humanoid, backend, ratio):
    if backend == "fast-simplification":
        pytest.importorskip("fast_simplification")
    else:
        humanoid = small_humanoid  # the NumPy collapse is ~100x slower
    d = decimate(humanoid, ratio, backend=backend)
    small = d.mesh
    target = ratio * humanoid.n_vertices
    assert abs(small.n_vertices - target) <= 0.03 * target + 2
    f = small.faces
    assert ((f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])).all()
    assert np.unique(np.sort(f, axis=1), axis=0).shape[0] == f.shape[0]
    assert np.array_equal(np.unique(f), np.arange(small.n_vertices))
    gt.Mesh(small.vertices, small.faces)  # valid again from scratch
    assert gt.MeshGraph(small).n_components == 1
    assert abs(small.area() / humanoid.mesh.area() - 1) < 0.03
    assert abs(mesh_scale(small) / mesh_scale(humanoid) - 1) < 0.06
    # every original vertex goes to a nearby small vertex, and every small vertex gets some
    assert d.vertex_map.shape == (humanoid.n_vertices,)
    assert np.array_equal(np.unique(d.vertex_map), np.arange(small.n_vertices))
    gap = np.linalg.norm(humanoid.vertices - small.vertices[d.vertex_map], axis=1)
    edge = np.median(gt.MeshGraph(small).edge_lengths)
    assert np.median(gap) < edge


def test_numpy_decimation_keeps_an_open_border_in_place():
    grid = _grid(12, seed=6, jitter=0.1)
    d = decimate(grid, 0.3, backend="numpy")
    assert abs(d.n_vertices - 0.3 * grid.n_vertices) <= 2
    lo, hi = grid.vertices.min(axis=0), grid.vertices.max(axis=0)
    slo, shi = d.mesh.vertices.min(axis=0), d.mesh.vertices.max(axis=0)
    assert np.allclose(slo[:2], lo[:2], atol=0.25) and np.allclose(shi[:2], hi[:2], atol=0.25)
    assert abs(d.mesh.area() / grid.area() - 1) < 0.05
    assert gt.MeshGraph(d.mesh).n_components == 1


def test_decimation_with_size_at_least_the_mesh_is_the_mesh(humanoid):
    d = decimate(humanoid, humanoid.n_vertices + 5)
    assert d.mesh is humanoid.mesh and np.array_equal(d.vertex_map, np.arange(humanoid.n_vertices))


def test_decimation_by_count(humanoid):
    pytest.importorskip("fast_simplification")
    assert abs(decimate(humanoid, 500).n_vertices - 500) <= 17


# -- prediction on big meshes ----------------------------------------------------------
def test_whole_mesh_prediction_equals_the_segmenters(segmenter, humanoid):
    P = predict_large(segmenter, humanoid, size=1.0, return_proba=True)
    assert np.allclose(P, segmenter.predict_proba(humanoid), rtol=0, atol=1e-12)


def test_whole_mesh_prediction_follows_the_segmenters_post_processing(segmenter, humanoid):
    import copy

    if "min_island" not in segmenter.get_params():
        pytest.skip("this VertexSegmenter has no min_island")
    for value in (0.0, 0.05):
        seg = copy.copy(segmenter).set_params(min_island=value)
        P = predict_large(seg, humanoid, size=1.0, return_proba=True)
        assert np.allclose(P, seg.predict_proba(humanoid), rtol=0, atol=1e-12)


@pytest.mark.parametrize("method, transfer", [("decimate", "map"), ("decimate", "geodesic"),
                                              ("sample", "geodesic"), ("sample", "nearest")])
def test_predict_large_is_close_to_signing_every_vertex(segmenter, big, method, transfer):
    if method == "decimate":
        pytest.importorskip("fast_simplification")
    big, full = big
    y = big.vertex_labels
    pred = predict_large(segmenter, big, method=method, size=0.2, transfer=transfer, random_state=0)
    assert pred.shape == (big.n_vertices,)
    assert set(np.unique(pred)) <= set(segmenter.classes_)
    acc = (pred == y).mean()
    # measured (seed 8, 3500 vertices, 20%): full 0.872; decimate 0.890 (map), 0.888
    # (geodesic); sample 0.872 (both transfers)
    assert acc > full - 0.05, (acc, full)
    assert acc > 0.75


def test_predict_large_without_smoothing_gives_raw_probabilities(segmenter, humanoid):
    P = predict_large(segmenter, humanoid, method="sample", size=0.3, smooth=False, random_state=1,
                      return_proba=True)
    assert P.shape == (humanoid.n_vertices, segmenter.classes_.size)
    assert np.allclose(P.sum(axis=1), 1.0)
    again = predict_large(segmenter, humanoid, method="sample", size=0.3, smooth=False, random_state=1,
                          return_proba=True)
    assert np.array_equal(P, again)


# -- errors ----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def grid():
    return _grid(5, seed=9)


def test_error_bad_method(grid):
    with pytest.raises(ValueError, match="method must be one of 'nearest', 'geodesic'"):
        transfer_labels(grid, np.zeros(25, int), grid, method="closest")


def test_error_k_with_geodesic(grid):
    with pytest.raises(ValueError, match="k=3 is for method='nearest'"):
        transfer_labels(grid, np.zeros(25, int), grid, method="geodesic", k=3)


def test_error_bad_k(grid):
    with pytest.raises(ValueError, match="k must be >= 1"):
        transfer_labels(grid, np.zeros(25, int), grid, k=0)


def test_error_values_shape(grid):
    with pytest.raises(ValueError, match=r"one row per source point: shape \(25,\)"):
        transfer_labels(grid, np.zeros(24, int), grid)


def test_error_values_type(grid):
    with pytest.raises(TypeError, match="integer labels"):
        transfer_labels(grid, np.array(["a"] * 25), grid)


def test_error_fractional_labels(grid):
    with pytest.raises(TypeError, match="non-integer values"):
        transfer_labels(grid, np.full(25, 0.5), grid)


def test_error_labels_below_minus_one(grid):
    with pytest.raises(ValueError, match="labels must be >= 0, or -1"):
        transfer_labels(grid, np.full(25, -2), grid)


def test_error_no_known_label(grid):
    with pytest.raises(ValueError, match="all are -1"):
        transfer_labels(grid, np.full(25, -1), grid)


def test_error_nonfinite_probabilities(grid):
    P = np.ones((25, 2))
    P[3, 1] = np.nan
    with pytest.raises(ValueError, match="must be finite"):
        transfer_labels(grid, P, grid)


def test_error_bad_target(grid):
    with pytest.raises(TypeError, match="target"):
        transfer_labels(grid, np.zeros(25, int), 42)


def test_error_bad_source(grid):
    with pytest.raises(ValueError, match=r"source must have shape \(n, 3\)"):
        transfer_labels(np.zeros((25, 2)), np.zeros(25, int), grid)


def test_error_seeds_out_of_range(grid):
    with pytest.raises(IndexError, match="seeds must be in 0..24"):
        geodesic_voronoi(grid, [3, 25])


@pytest.mark.parametrize("size, exc, match", [
    (0, ValueError, "size must be an int >= 1"),
    (1.5, ValueError, r"fraction in \(0, 1\], got 1.5"),
    ("half", TypeError, "size must be an int >= 1"),
    (True, TypeError, "size must be an int >= 1"),
])
def test_error_bad_size(grid, size, exc, match):
    with pytest.raises(exc, match=match):
        decimate(grid, size)


def test_error_too_few_vertices(grid):
    with pytest.raises(ValueError, match="at least 4 vertices"):
        decimate(grid, 3)


def test_error_bad_backend(grid):
    with pytest.raises(ValueError, match="backend must be one of 'auto', 'fast-simplification', 'numpy'"):
        decimate(grid, 0.5, backend="vtk")


def test_error_bad_aggressiveness(grid):
    with pytest.raises(ValueError, match=r"aggressiveness must be a number in \[0, 10\]"):
        decimate(grid, 0.5, aggressiveness=11)


def test_error_not_a_segmenter(grid):
    with pytest.raises(TypeError, match="segmenter must be a fitted VertexSegmenter"):
        predict_large(ExtraTreesClassifier(), grid)


def test_error_unfitted_segmenter(grid):
    from sklearn.exceptions import NotFittedError

    with pytest.raises(NotFittedError, match="not fitted"):
        predict_large(VertexSegmenter(), grid)


def test_error_bad_large_method(segmenter, grid):
    with pytest.raises(ValueError, match="method must be one of 'decimate', 'sample'"):
        predict_large(segmenter, grid, method="subsample")


def test_error_map_transfer_needs_decimation(segmenter, grid):
    with pytest.raises(ValueError, match="transfer must be one of 'nearest', 'geodesic', got 'map'"):
        predict_large(segmenter, grid, method="sample", transfer="map")


def test_error_smooth_not_bool(segmenter, grid):
    with pytest.raises(TypeError, match="smooth must be True or False"):
        predict_large(segmenter, grid, smooth="yes")


def test_error_missing_fast_simplification(grid, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "fast_simplification", None)  # import now fails
    with pytest.raises(ImportError, match="pip install fast-simplification"):
        decimate(grid, 0.5, backend="fast-simplification")
    d = decimate(grid, 0.5)  # "auto" falls back to the NumPy collapse
    assert abs(d.n_vertices - 12.5) <= 1
