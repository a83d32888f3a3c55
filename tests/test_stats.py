"""MMD two-sample test: the statistic against the definition written as loops,
the null calibration, power, seeds, the kernels against gudhi.representations,
and every error path."""

import numpy as np
import pytest
from scipy.spatial.distance import cdist, pdist
from scipy.stats import binom

from geodesic_tda import DiagramSet, stats
from geodesic_tda.stats import (
    MMDResult,
    mmd_point_test,
    mmd_test,
    sliced_wasserstein_distances,
)
from geodesic_tda.vectorize import Landscape


def loop_mmd(K, m, unbiased=True):
    """MMD^2 of Gretton et al. (2012) written term by term: X = first m rows."""
    N = K.shape[0]
    n = N - m
    X, Y = range(m), range(m, N)
    if unbiased:
        xx = sum(K[i, j] for i in X for j in X if i != j) / (m * (m - 1))
        yy = sum(K[i, j] for i in Y for j in Y if i != j) / (n * (n - 1))
    else:
        xx = sum(K[i, j] for i in X for j in X) / (m * m)
        yy = sum(K[i, j] for i in Y for j in Y) / (n * n)
    xy = sum(K[i, j] for i in X for j in Y) / (m * n)
    return xx + yy - 2 * xy


def random_diagrams(rng, k, scale=1.0, with_essential=True):
    """k diagrams shaped like geodesic H0 ones: birth < death <= 0, one essential point."""
    out = []
    for _ in range(k):
        p = rng.integers(0, 8)
        b = -rng.uniform(0.2, 2.0, size=p) * scale
        d = b + rng.uniform(0.0, 1.0, size=p) * (-b)
        pts = np.column_stack([b, d])
        if with_essential:
            pts = np.vstack([[-2.5 * scale, np.inf], pts])
        out.append(pts)
    return out


# -- the statistic ---------------------------------------------------------------------


@pytest.mark.parametrize("unbiased", [True, False])
def test_statistic_equals_loop_formula(unbiased):
    rng = np.random.default_rng(1)
    X, Y = rng.normal(size=(7, 3)), rng.normal(0.5, size=(9, 3))
    r = mmd_test(X, Y, bandwidth=1.3, unbiased=unbiased, n_permutations=10, random_state=0)
    Z = np.vstack([X, Y])
    K = np.exp(-cdist(Z, Z, "sqeuclidean") / (2 * 1.3**2))
    assert r.statistic == pytest.approx(loop_mmd(K, 7, unbiased), rel=1e-12, abs=1e-14)
    assert r.sizes == (7, 9) and r.unbiased is unbiased and r.bandwidth == 1.3


@pytest.mark.parametrize("unbiased", [True, False])
def test_permutation_statistics_equal_loop_formula(unbiased):
    """Each row of the vectorized engine equals the loop formula on the relabelled sample."""
    rng = np.random.default_rng(2)
    Z = rng.normal(size=(11, 2))
    K = np.exp(-cdist(Z, Z, "sqeuclidean"))
    m = 5
    A = np.zeros((6, 11))
    perms = [rng.permutation(11) for _ in range(6)]
    for r, p in enumerate(perms):
        A[r, p[:m]] = 1.0
    got = stats._mmd_from_indicators(K, A, m, unbiased, K.sum(axis=1), K.sum())
    for r, p in enumerate(perms):
        Kp = K[np.ix_(p, p)]
        assert got[r] == pytest.approx(loop_mmd(Kp, m, unbiased), rel=1e-12, abs=1e-14)


def test_null_distribution_is_a_set_of_relabellings():
    """Every permutation statistic is one of the C(6, 3) relabelling values."""
    from itertools import combinations

    rng = np.random.default_rng(3)
    Z = rng.normal(size=(6, 2))
    r = mmd_test(Z[:3], Z[3:], bandwidth=1.0, n_permutations=200, random_state=1)
    K = np.exp(-cdist(Z, Z, "sqeuclidean") / 2)
    values = []
    for c in combinations(range(6), 3):
        p = list(c) + [i for i in range(6) if i not in c]
        values.append(loop_mmd(K[np.ix_(p, p)], 3))
    values = np.array(values)
    assert np.all(np.min(np.abs(r.null_distribution[:, None] - values[None, :]), axis=1) < 1e-12)
    # p-value by its definition
    expected = (1 + np.sum(r.null_distribution >= r.statistic - 1e-12)) / 201
    assert r.p_value == pytest.approx(expected)
    assert 1 / 201 <= r.p_value <= 1


def test_median_heuristic_is_median_pairwise_distance():
    rng = np.random.default_rng(4)
    X, Y = rng.normal(size=(10, 4)), rng.normal(size=(12, 4))
    r = mmd_test(X, Y, n_permutations=5, random_state=0)
    assert r.bandwidth == pytest.approx(np.median(pdist(np.vstack([X, Y]))), rel=1e-10)


def test_median_heuristic_falls_back_when_most_points_coincide():
    X = np.zeros((10, 2))
    Y = np.zeros((10, 2))
    Y[0] = [1.0, 0.0]
    Y[1] = [3.0, 0.0]
    r = mmd_test(X, Y, n_permutations=5, random_state=0)
    pos = pdist(np.vstack([X, Y]))
    assert r.bandwidth == pytest.approx(np.median(pos[pos > 0]))


def test_precomputed_matches_gaussian_and_ignores_row_order():
    rng = np.random.default_rng(5)
    X, Y = rng.normal(size=(8, 2)), rng.normal(0.3, size=(6, 2))
    a = mmd_test(X, Y, bandwidth=0.7, n_permutations=300, random_state=7)
    Z = np.vstack([X, Y])
    K = np.exp(-cdist(Z, Z, "sqeuclidean") / (2 * 0.7**2))
    labels = np.array(["x"] * 8 + ["y"] * 6)
    b = mmd_test(K, kernel="precomputed", labels=labels, n_permutations=300, random_state=7)
    assert b.statistic == pytest.approx(a.statistic, rel=1e-12)
    assert b.p_value == a.p_value
    np.testing.assert_allclose(b.null_distribution, a.null_distribution, rtol=1e-12, atol=1e-15)
    assert b.kernel == "precomputed" and b.bandwidth is None
    perm = rng.permutation(14)
    c = mmd_test(K[np.ix_(perm, perm)], kernel="precomputed", labels=labels[perm], n_permutations=10)
    assert c.statistic == pytest.approx(a.statistic, rel=1e-12)


# -- calibration, power, seeds -------------------------------------------------------------


def test_rejection_rate_under_the_null_is_within_a_binomial_band():
    reps, B, alpha = 200, 200, 0.05
    rejections = 0
    for seed in range(reps):
        rng = np.random.default_rng(1000 + seed)
        X, Y = rng.normal(size=(15, 2)), rng.normal(size=(15, 2))
        rejections += mmd_test(X, Y, n_permutations=B, random_state=seed).p_value <= alpha
    # P(p <= alpha) under H0 is floor(alpha (B + 1)) / (B + 1) for a permutation test
    level = np.floor(alpha * (B + 1)) / (B + 1)
    lo, hi = binom.interval(0.999, reps, level)
    assert lo <= rejections <= hi, rejections


def test_rejection_rate_under_the_null_on_diagrams():
    reps = 60
    rejections = 0
    for seed in range(reps):
        rng = np.random.default_rng(seed)
        X, Y = random_diagrams(rng, 12), random_diagrams(rng, 12)
        rejections += mmd_test(X, Y, n_permutations=100, random_state=seed).p_value <= 0.05
    lo, hi = binom.interval(0.999, reps, np.floor(0.05 * 101) / 101)
    assert lo <= rejections <= hi, rejections


def test_clear_alternative_is_rejected():
    rng = np.random.default_rng(6)
    X, Y = rng.normal(size=(30, 2)), rng.normal(2.0, size=(30, 2))
    r = mmd_test(X, Y, n_permutations=500, random_state=0)
    assert r.p_value == pytest.approx(1 / 501)
    assert r.reject(0.05) and r.reject(0.01)
    # diagrams: one family at twice the scale of the other
    X, Y = random_diagrams(rng, 30), random_diagrams(rng, 30, scale=2.0)
    for kernel in ("gaussian", "sliced_wasserstein"):
        assert mmd_test(X, Y, kernel=kernel, n_permutations=200, random_state=0).p_value < 0.01


def test_reproducible_with_a_seed():
    rng = np.random.default_rng(7)
    X, Y = rng.normal(size=(20, 3)), rng.normal(size=(25, 3))
    a = mmd_test(X, Y, n_permutations=100, random_state=42)
    b = mmd_test(X, Y, n_permutations=100, random_state=42)
    c = mmd_test(X, Y, n_permutations=100, random_state=43)
    assert a.statistic == b.statistic and a.p_value == b.p_value
    np.testing.assert_array_equal(a.null_distribution, b.null_distribution)
    assert not np.array_equal(a.null_distribution, c.null_distribution)
    g = mmd_test(X, Y, n_permutations=100, random_state=np.random.default_rng(42))
    np.testing.assert_array_equal(a.null_distribution, g.null_distribution)


def test_many_permutations_span_several_chunks(monkeypatch):
    monkeypatch.setattr(stats, "_CHUNK_ENTRIES", 64)
    rng = np.random.default_rng(8)
    X, Y = rng.normal(size=(10, 2)), rng.normal(size=(10, 2))
    r = mmd_test(X, Y, n_permutations=37, random_state=0)
    assert r.null_distribution.shape == (37,) and np.isfinite(r.null_distribution).all()


# -- diagrams, vectorizers, kernels --------------------------------------------------------


def test_diagrams_are_vectorized_with_landscapes_after_dropping_essential_points():
    gr = pytest.importorskip("gudhi.representations")
    rng = np.random.default_rng(9)
    X, Y = random_diagrams(rng, 10), random_diagrams(rng, 12)
    r = mmd_test(X, Y, n_permutations=50, random_state=3)
    finite = [d[np.isfinite(d[:, 1])] for d in X + Y]
    V = gr.Landscape(num_landscapes=5, resolution=100).fit(finite).transform(finite)
    v = mmd_test(V[:10], V[10:], n_permutations=50, random_state=3)
    assert r.statistic == pytest.approx(v.statistic, rel=1e-10)
    assert r.bandwidth == pytest.approx(v.bandwidth, rel=1e-10)
    ds = mmd_test(DiagramSet.from_list(X), DiagramSet.from_list(Y), n_permutations=50, random_state=3)
    assert ds.statistic == pytest.approx(r.statistic, rel=1e-12)


def test_a_given_vectorizer_is_cloned_not_fitted():
    gr = pytest.importorskip("gudhi.representations")
    rng = np.random.default_rng(11)
    X, Y = random_diagrams(rng, 8), random_diagrams(rng, 8)
    vec = gr.Silhouette(resolution=30)
    r = mmd_test(X, Y, vectorizer=vec, n_permutations=20, random_state=0)
    assert not hasattr(vec, "grid_") and np.isfinite(r.statistic)


def test_sliced_wasserstein_distances_match_gudhi():
    gr = pytest.importorskip("gudhi.representations")
    rng = np.random.default_rng(12)
    D = random_diagrams(rng, 12) + [np.empty((0, 2)), np.array([[-1.0, np.inf]])]
    finite = [d[np.isfinite(d[:, 1])] for d in D]
    for M in (2, 10, 37):
        ref = gr.SlicedWassersteinDistance(num_directions=M).fit(finite).transform(finite)
        ours = sliced_wasserstein_distances(D, num_directions=M)
        np.testing.assert_allclose(ours, ref, rtol=1e-10, atol=1e-12)
    E = random_diagrams(rng, 5)
    ref = gr.SlicedWassersteinDistance(num_directions=10).fit(
        [e[np.isfinite(e[:, 1])] for e in E]
    ).transform(finite)
    np.testing.assert_allclose(sliced_wasserstein_distances(D, E), ref, rtol=1e-10, atol=1e-12)


def test_sliced_wasserstein_kernel_matches_gudhi_kernel_object():
    gr = pytest.importorskip("gudhi.representations")
    rng = np.random.default_rng(13)
    X, Y = random_diagrams(rng, 9), random_diagrams(rng, 7)
    named = mmd_test(X, Y, kernel="sliced_wasserstein", bandwidth=0.8, n_permutations=100, random_state=5)
    obj = gr.SlicedWassersteinKernel(num_directions=10, bandwidth=0.8)
    viagudhi = mmd_test(X, Y, kernel=obj, n_permutations=100, random_state=5)
    assert named.statistic == pytest.approx(viagudhi.statistic, rel=1e-10)
    np.testing.assert_allclose(named.null_distribution, viagudhi.null_distribution, rtol=1e-9, atol=1e-14)
    assert named.kernel == "sliced_wasserstein" and viagudhi.kernel == "SlicedWassersteinKernel"
    med = mmd_test(X, Y, kernel="sliced_wasserstein", n_permutations=10)
    S = sliced_wasserstein_distances(X + Y)
    assert med.bandwidth == pytest.approx(np.median(S[np.triu_indices(16, 1)]))


def test_callable_kernel_equals_gaussian():
    rng = np.random.default_rng(14)
    X, Y = rng.normal(size=(6, 2)), rng.normal(size=(7, 2))

    def k(a, b):
        return float(np.exp(-np.sum((a - b) ** 2) / 2.0))

    a = mmd_test(X, Y, kernel=k, n_permutations=50, random_state=1)
    b = mmd_test(X, Y, bandwidth=1.0, n_permutations=50, random_state=1)
    assert a.statistic == pytest.approx(b.statistic, rel=1e-12)
    assert a.kernel == "k" and a.bandwidth is None
    # on diagrams, the callable receives finite diagrams (or vectors with a vectorizer)
    D = random_diagrams(rng, 6)
    seen = []
    mmd_test(D[:3], D[3:], kernel=lambda u, v: seen.append(u) or 1.0, n_permutations=5)
    assert all(np.isfinite(s).all() for s in seen)


def test_point_level_variant_pools_the_points_of_two_diagrams():
    rng = np.random.default_rng(15)
    d1 = random_diagrams(rng, 1)[0]
    d2 = np.vstack([[-3.0, np.inf], rng.uniform(-1, 0, size=(6, 2))])
    d2[:, 0] = np.minimum(d2[:, 0], d2[:, 1] - 0.01)
    if len(d1) < 3:
        d1 = np.vstack([d1, [[-1.0, -0.5], [-0.8, -0.2]]])
    r = mmd_point_test(d1, d2, n_permutations=99, random_state=0)
    f1, f2 = d1[np.isfinite(d1[:, 1])], d2[np.isfinite(d2[:, 1])]
    ref = mmd_test(f1, f2, n_permutations=99, random_state=0)
    assert r.statistic == ref.statistic and r.p_value == ref.p_value
    assert r.sizes == (len(f1), len(f2))


# -- errors ------------------------------------------------------------------------------------


def _xy():
    rng = np.random.default_rng(0)
    return rng.normal(size=(5, 2)), rng.normal(size=(5, 2))


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        (dict(kernel="laplace"), ValueError, "kernel must be one of"),
        (dict(kernel=3), TypeError, "kernel must be a string"),
        (dict(bandwidth="scott"), ValueError, "bandwidth must be 'median'"),
        (dict(bandwidth=-1.0), ValueError, "positive finite"),
        (dict(bandwidth=np.nan), ValueError, "positive finite"),
        (dict(bandwidth=[1.0]), TypeError, "bandwidth must be"),
        (dict(n_permutations=0), ValueError, "n_permutations must be >= 1"),
        (dict(n_permutations=10.5), TypeError, "n_permutations must be an int"),
        (dict(unbiased="yes"), TypeError, "unbiased must be True or False"),
        (dict(random_state="seed"), TypeError, "random_state must be"),
        (dict(vectorizer=object()), ValueError, "vectorizer applies to diagrams"),
        (dict(kernel="sliced_wasserstein"), ValueError, "compares diagrams"),
        (dict(labels=[0, 1]), ValueError, "labels are only used"),
        (dict(kernel=lambda a, b: 1.0, bandwidth=2.0), ValueError, "no effect with a user kernel"),
    ],
)
def test_bad_arguments(kwargs, exc, match):
    X, Y = _xy()
    with pytest.raises(exc, match=match):
        mmd_test(X, Y, **kwargs)


def test_bad_samples():
    X, Y = _xy()
    with pytest.raises(ValueError, match="Y is missing"):
        mmd_test(X)
    with pytest.raises(ValueError, match="same length"):
        mmd_test(X, np.zeros((5, 3)))
    with pytest.raises(ValueError, match="of one kind"):
        mmd_test(X, [np.zeros((2, 2))])
    with pytest.raises(ValueError, match="at least 2 elements"):
        mmd_test(X, Y[:1])
    assert mmd_test(X, Y[:1], unbiased=False, n_permutations=5).sizes == (5, 1)
    with pytest.raises(ValueError, match="must be finite"):
        mmd_test(X, np.full((3, 2), np.inf))
    with pytest.raises(ValueError, match="is empty"):
        mmd_test(X, [])
    with pytest.raises(TypeError, match="must be a DiagramSet"):
        mmd_test(X, "Y")
    with pytest.raises(ValueError, match="must be a DiagramSet"):
        mmd_test(X, np.zeros((2, 2, 2)))
    with pytest.raises(ValueError, match="different lengths"):
        mmd_test(X, [np.zeros(2), np.zeros(3)])
    with pytest.raises(ValueError, match="list of \\(p, 2\\) diagrams"):
        mmd_test(X, [np.zeros((2, 3))])
    with pytest.raises(ValueError, match="contains NaN"):
        mmd_test([np.zeros((1, 2))] * 3, [np.full((1, 2), np.nan)] * 3)
    with pytest.raises(TypeError, match="fit and transform"):
        mmd_test([np.zeros((1, 2))] * 3, [np.ones((1, 2))] * 3, vectorizer=len)
    with pytest.raises(ValueError, match="no effect with kernel='sliced_wasserstein'"):
        mmd_test([np.zeros((1, 2))] * 3, [np.ones((1, 2))] * 3, kernel="sliced_wasserstein",
                 vectorizer=Landscape())


def test_bad_precomputed():
    K = np.eye(4)
    with pytest.raises(ValueError, match="needs labels"):
        mmd_test(K, kernel="precomputed")
    with pytest.raises(ValueError, match="leave Y as None"):
        mmd_test(K, K, kernel="precomputed", labels=[0, 0, 1, 1])
    with pytest.raises(ValueError, match="must be square"):
        mmd_test(np.ones((4, 3)), kernel="precomputed", labels=[0, 0, 1, 1])
    with pytest.raises(ValueError, match="symmetric"):
        mmd_test(np.triu(np.ones((4, 4))), kernel="precomputed", labels=[0, 0, 1, 1])
    with pytest.raises(ValueError, match="exactly two values"):
        mmd_test(K, kernel="precomputed", labels=[0, 1, 2, 2])
    with pytest.raises(ValueError, match="one entry per row"):
        mmd_test(K, kernel="precomputed", labels=[0, 1])
    with pytest.raises(ValueError, match="bandwidth has no effect"):
        mmd_test(K, kernel="precomputed", labels=[0, 0, 1, 1], bandwidth=1.0)
    with pytest.raises(ValueError, match="vectorizer has no effect"):
        mmd_test(K, kernel="precomputed", labels=[0, 0, 1, 1], vectorizer=Landscape())
    with pytest.raises(ValueError, match="must be finite"):
        mmd_test(np.full((4, 4), np.nan), kernel="precomputed", labels=[0, 0, 1, 1])


def test_bad_user_kernel_output():
    X, Y = _xy()
    with pytest.raises(ValueError, match="finite"):
        mmd_test(X, Y, kernel=lambda a, b: np.nan)


def test_bad_sliced_wasserstein_arguments():
    D = [np.array([[-1.0, -0.5]])] * 2
    with pytest.raises(ValueError, match="num_directions must be >= 2"):
        sliced_wasserstein_distances(D, num_directions=1)
    with pytest.raises(ValueError, match="X must be persistence diagrams"):
        sliced_wasserstein_distances(np.zeros((3, 4)))
    with pytest.raises(ValueError, match="Y must be persistence diagrams"):
        sliced_wasserstein_distances(D, np.zeros((3, 4)))


def test_point_test_rejects_non_diagrams():
    with pytest.raises(ValueError, match="diagram_x must be a \\(p, 2\\) diagram"):
        mmd_point_test(np.zeros((3, 3)), np.zeros((3, 2)))


def test_reject_checks_alpha():
    r = MMDResult(0.0, 0.5, np.zeros(3), 3, "gaussian", 1.0)
    assert not r.reject(0.05)
    assert r.as_dict()["p_value"] == 0.5 and "null_distribution" not in r.as_dict()
    assert r.as_dict(null_distribution=True)["null_distribution"] == [0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match="alpha must be in"):
        r.reject(1.5)


# -- families from meshes (needs the engine) -----------------------------------------------


def _sphere():
    trimesh = pytest.importorskip("trimesh")
    return trimesh.creation.icosphere(subdivisions=2)


def test_diagram_family_draws_distinct_basepoints_and_normalizes():
    pytest.importorskip("geodesic_tda.persistence", reason="the engine is not built")
    from geodesic_tda.mesh import as_mesh

    mesh = as_mesh(_sphere())
    a = stats.diagram_family(mesh, 25, seed=3)
    b = stats.diagram_family(mesh, 25, seed=3, normalize=True)
    u = stats.diagram_family(mesh, 25, seed=3, sampling="uniform")
    assert len(a) == 25 and len(np.unique(a.basepoints)) == 25
    assert np.all(np.diff(a.basepoints) > 0) and len(u) == 25
    np.testing.assert_array_equal(a.basepoints, b.basepoints)
    np.testing.assert_allclose(b.pairs * np.sqrt(mesh.area()), a.pairs, rtol=1e-12)
    assert b.metadata["scale"] == pytest.approx(np.sqrt(mesh.area()))
    c = stats.diagram_family(mesh, 25, seed=3)
    assert a == c
    everyone = stats.diagram_family(mesh, mesh.n_vertices, seed=0)
    assert sorted(everyone.basepoints) == list(range(mesh.n_vertices))


def test_diagram_family_errors():
    pytest.importorskip("geodesic_tda.persistence", reason="the engine is not built")
    mesh = _sphere()
    with pytest.raises(ValueError, match="n_basepoints must be at most"):
        stats.diagram_family(mesh, 10_000)
    with pytest.raises(ValueError, match="sampling must be one of"):
        stats.diagram_family(mesh, 5, sampling="poisson")
    with pytest.raises(TypeError, match="normalize must be True or False"):
        stats.diagram_family(mesh, 5, normalize="yes")
    # coordinates whose areas overflow: refused where the mesh is built (gt.Mesh's range check)
    huge = (np.asarray(mesh.vertices) * 1e155, np.asarray(mesh.faces))
    with pytest.raises(ValueError, match=r"vertices must have coordinates of magnitude at most 1e\+40, but vertex 0 "
                                         r"is .* rescale the mesh"):
        stats.diagram_family(huge, 5)


def test_compare_meshes_same_and_different_shapes():
    pytest.importorskip("geodesic_tda.persistence", reason="the engine is not built")
    trimesh = pytest.importorskip("trimesh")
    sphere = _sphere()
    box = trimesh.creation.box(extents=(4.0, 1.0, 1.0))
    box = box.subdivide().subdivide().subdivide()
    same = stats.compare_meshes(sphere, sphere, n_basepoints=30, n_permutations=199, seed=1)
    diff = stats.compare_meshes(sphere, box, n_basepoints=30, n_permutations=199, seed=1)
    assert same.p_value > 0.01
    assert diff.p_value < 0.01
