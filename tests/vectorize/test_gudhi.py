"""Vectorizers: agreement with gudhi.representations, the definition of the topological
vector, scikit-learn manners, errors."""

from __future__ import annotations

import contextlib
import io
import itertools

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.ensemble import RandomForestClassifier
from sklearn.exceptions import NotFittedError
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import MinMaxScaler

from geodesic_tda import DiagramSet
from geodesic_tda import vectorize as V

G = pytest.importorskip("gudhi.representations")

VECTORIZERS = ["Landscape", "Silhouette", "PersistenceImage", "BettiCurve", "TopologicalVector"]


def random_diagrams(seed, k=40, max_points=12, empty_fraction=0.2, essential=False):
    """Random diagrams (birth < death), some empty, optionally with (b, inf) points."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(k):
        m = 0 if rng.random() < empty_fraction else int(rng.integers(1, max_points))
        b = rng.normal(size=m)
        d = b + rng.exponential(1.0, size=m)
        diag = np.column_stack([b, d])
        if essential and m:
            diag[rng.integers(m), 1] = np.inf
        out.append(diag)
    return out


def gudhi_quiet(est, X, method="fit_transform"):
    with contextlib.redirect_stdout(io.StringIO()):  # gudhi prints on degenerate ranges
        out = getattr(est, method)(X)
    return out if method == "fit" else np.asarray(out, dtype=float)


def close(a, b):
    np.testing.assert_allclose(np.asarray(a, float), np.asarray(b, float), rtol=1e-9, atol=1e-9)


def weight_persistence(p):
    return (p[1] - p[0]) ** 2


def weight_pi(p):
    return p[1]


# ----------------------------------------------------------------------------------------------
# agreement with GUDHI
# ----------------------------------------------------------------------------------------------
PARAMS = {
    "Landscape": [{}, {"num_landscapes": 1, "resolution": 7}, {"num_landscapes": 9, "resolution": 33},
                  {"sample_range": [-1.0, np.nan]}, {"sample_range": [-2.0, 3.0]},
                  {"keep_endpoints": True, "resolution": 10}],
    "Silhouette": [{}, {"weight": weight_persistence, "resolution": 17},
                   {"sample_range": [np.nan, 0.5]}, {"keep_endpoints": True}],
    "PersistenceImage": [{}, {"bandwidth": 0.1, "resolution": [7, 3], "weight": weight_pi},
                         {"im_range": [-1.0, 1.0, np.nan, np.nan], "bandwidth": 0.3}],
    "BettiCurve": [{}, {"resolution": 13, "sample_range": [-1.0, 2.0]}, {"resolution": None},
                   {"keep_endpoints": True}],
}


@pytest.mark.parametrize(
    "name, params", [(n, p) for n, ps in PARAMS.items() for p in ps],
    ids=lambda x: x if isinstance(x, str) else ",".join(sorted(x)) or "defaults",
)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_matches_gudhi_on_random_diagrams(name, params, seed):
    X = random_diagrams(seed)
    ours = getattr(V, name)(**params)
    ref = getattr(G, name)(**params)
    close(ours.fit_transform(X), gudhi_quiet(ref, X))
    # a DiagramSet gives the same as the list, and transform of new data uses the fitted grid
    Y = random_diagrams(seed + 100, k=15)
    close(ours.transform(DiagramSet.from_list(Y)), gudhi_quiet(ref, Y, "transform"))


@pytest.mark.parametrize("name", ["Landscape", "Silhouette", "PersistenceImage", "BettiCurve"])
def test_matches_gudhi_on_larger_diagrams(name):
    # many points per diagram, so landscapes need real selection among overlapping tents
    X = random_diagrams(7, k=30, max_points=80, empty_fraction=0.0)
    close(getattr(V, name)().fit_transform(X), gudhi_quiet(getattr(G, name)(), X))


@pytest.mark.parametrize("name", ["Landscape", "Silhouette", "PersistenceImage", "BettiCurve"])
def test_empty_diagrams_match_gudhi(name):
    X = [np.empty((0, 2)), np.empty((0, 2))]
    ours = getattr(V, name)().fit_transform(X)
    close(ours, gudhi_quiet(getattr(G, name)(), X))
    assert np.all(ours == 0)
    # fitted on empty diagrams, then asked about a real one: same as gudhi too
    est = getattr(V, name)().fit(X)
    ref = getattr(G, name)()
    gudhi_quiet(ref, X, "fit")
    Y = [np.array([[0.0, 1.0]])]
    close(est.transform(Y), gudhi_quiet(ref, Y, "transform"))


@pytest.mark.parametrize("name", VECTORIZERS)
def test_empty_set_gives_zero_rows(name):
    est = getattr(V, name)().fit([np.array([[0.0, 1.0]])])
    for X in ([], DiagramSet.from_list([])):
        out = est.transform(X)
        assert out.shape[0] == 0


def test_persistence_image_and_betti_curve_with_infinite_points_match_gudhi_transform():
    X = random_diagrams(3, essential=True)
    pi = V.PersistenceImage(im_range=[-2.0, 2.0, 0.0, 3.0]).fit(X)
    close(pi.transform(X), gudhi_quiet(G.PersistenceImage(im_range=[-2.0, 2.0, 0.0, 3.0]), X))
    bc = V.BettiCurve(sample_range=[-2.0, 2.0]).fit(X)
    close(bc.transform(X), gudhi_quiet(G.BettiCurve(sample_range=[-2.0, 2.0]), X))
    # fit learns from the finite points only (gudhi raises for the image)
    finite = [d[np.isfinite(d[:, 1])] for d in X]
    close(V.PersistenceImage().fit(X).im_range_, V.PersistenceImage().fit(finite).im_range_)
    assert np.all(np.isfinite(V.BettiCurve().fit(X).grid_))
    # an essential point is counted from its birth on
    out = V.BettiCurve(predefined_grid=np.array([-1.0, 0.0, 5.0, np.inf])).fit_transform(
        [np.array([[0.0, np.inf]])]
    )
    assert out.tolist() == [[0, 1, 1, 0]]


@pytest.mark.parametrize("name", ["Landscape", "Silhouette"])
def test_infinite_points_are_refused_with_a_way_out(name):
    X = [np.array([[-2.0, np.inf], [-1.5, -1.0]])]
    with pytest.raises(ValueError, match="infinite death.*DiagramSelector"):
        getattr(V, name)().fit(X)
    est = getattr(V, name)().fit([np.array([[-1.5, -1.0]])])
    with pytest.raises(ValueError, match="1 points with infinite death"):
        est.transform(X)
    # the documented ways out work
    sel = V.DiagramSelector(use=True).fit_transform(X)
    clamp = V.DiagramScaler(use=True, scalers=[([1], V.Clamping(maximum=0.0))]).fit_transform(X)
    assert getattr(V, name)().fit_transform(sel).shape[0] == 1
    assert getattr(V, name)().fit_transform(clamp).shape[0] == 1


def test_landscape_unsorted_fixed_grid_learned_past_the_data():
    # sample_range [nan, x] with x below every birth: the learned grid decreases; gudhi evaluates
    # each grid point independently, and so do we
    X = [np.array([[1.0, 3.0], [2.0, 2.5]])]
    for name in ["Landscape", "Silhouette"]:
        close(getattr(V, name)(sample_range=[np.nan, 0.5], resolution=6).fit_transform(X),
              gudhi_quiet(getattr(G, name)(sample_range=[np.nan, 0.5], resolution=6), X))


def test_call_on_one_diagram_matches_gudhi():
    d = np.array([[0.0, 1.0], [0.5, 2.0]])
    close(V.Landscape(resolution=9)(d), gudhi_quiet(G.Landscape(resolution=9), [d]).ravel())
    est = V.Silhouette(resolution=9)
    est(d)
    assert not hasattr(est, "grid_")  # __call__ on an unfitted estimator fits a clone


# ----------------------------------------------------------------------------------------------
# TopologicalVector: the definition, and GUDHI's order dependence
# ----------------------------------------------------------------------------------------------
def brute_topological_vector(diagram, threshold):
    values = []
    for p, q in itertools.combinations(np.asarray(diagram, float), 2):
        dist = max(abs(p[0] - q[0]), 0.0 if p[1] == q[1] else abs(p[1] - q[1]))
        values.append(min(dist, (p[1] - p[0]) / 2, (q[1] - q[0]) / 2))
    values = sorted(values, reverse=True)[:threshold]
    return np.array(values + [0.0] * (threshold - len(values)))


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("threshold", [1, 10, 50])
def test_topological_vector_is_the_definition(seed, threshold):
    X = random_diagrams(seed, k=25, max_points=20)
    got = V.TopologicalVector(threshold=threshold).fit_transform(X)
    want = np.array([brute_topological_vector(d, threshold) for d in X])
    close(got, want)


def test_topological_vector_with_infinite_points_uses_extended_reals():
    X = random_diagrams(5, k=20, essential=True)
    X.append(np.array([[-3.0, np.inf], [-1.0, np.inf], [-2.0, -1.0]]))
    got = V.TopologicalVector(threshold=12).fit_transform(X)
    close(got, np.array([brute_topological_vector(d, 12) for d in X]))
    assert np.all(np.isfinite(got))
    # (essential, q) scores pers(q)/2; two essential points score |b_p - b_q|
    close(got[-1, :3], [2.0, 0.5, 0.5])


def test_topological_vector_threshold_minus_one_is_largest_diagram():
    X = [np.array([[0.0, 1.0], [0.0, 3.0], [1.0, 2.0]]), np.array([[0.0, 1.0]])]
    assert V.TopologicalVector(threshold=-1).fit_transform(X).shape == (2, 3)
    assert gudhi_quiet(G.TopologicalVector(threshold=-1), X).shape == (2, 3)


def test_topological_vector_does_not_depend_on_point_order_unlike_gudhi():
    a = np.array([[0.0, 1.0], [0.0, 10.0]])
    b = a[::-1].copy()
    ours = V.TopologicalVector(threshold=1)
    assert ours.fit_transform([a])[0, 0] == 0.5
    assert ours.fit_transform([b])[0, 0] == 0.5
    # GUDHI 3.13 computes min(||p_i - p_j||, pers(p_j)/2) for i < j only
    ga = gudhi_quiet(G.TopologicalVector(threshold=1), [a])[0, 0]
    gb = gudhi_quiet(G.TopologicalVector(threshold=1), [b])[0, 0]
    if ga == gb:
        pytest.fail(f"gudhi's TopologicalVector no longer depends on point order ({ga}): "
                    "update the note in the TopologicalVector docstring")
    assert {ga, gb} == {5.0, 0.5}


def test_topological_vector_matches_gudhi_when_points_sorted_by_persistence():
    # sorted by decreasing persistence, gudhi's min(dist, pers_j/2) with j > i is the definition
    X = random_diagrams(11, k=20)
    X = [d[np.argsort(d[:, 0] - d[:, 1], kind="stable")] for d in X]
    close(V.TopologicalVector().fit_transform(X), gudhi_quiet(G.TopologicalVector(), X))


# ----------------------------------------------------------------------------------------------
# preprocessing
# ----------------------------------------------------------------------------------------------
def test_diagram_selector_matches_gudhi():
    X = random_diagrams(4, essential=True)
    for kw in [{"use": True}, {"use": True, "point_type": "essential"}, {"use": True, "limit": 0.5},
               {"use": False}]:
        ours = V.DiagramSelector(**kw).fit_transform(X)
        ref = G.DiagramSelector(**kw).fit_transform(X)
        assert len(ours) == len(ref)
        for a, b in zip(ours, ref):
            np.testing.assert_array_equal(a, b)


def test_diagram_selector_keeps_a_diagram_set():
    ds = DiagramSet.from_list(random_diagrams(4, essential=True), basepoints=np.arange(40) + 7,
                              metadata={"essential": "inf"})
    out = V.DiagramSelector(use=True).fit_transform(ds)
    assert isinstance(out, DiagramSet)
    assert out == ds.finite()
    assert V.DiagramSelector().fit_transform(ds) is ds  # use=False passes through, as gudhi


def test_diagram_scaler_matches_gudhi_and_leaves_its_scalers_alone():
    X = [d for d in random_diagrams(6) if len(d)]
    scaler = MinMaxScaler()
    ours = V.DiagramScaler(use=True, scalers=[([0, 1], scaler)])
    out = ours.fit_transform(DiagramSet.from_list(X))
    assert not hasattr(scaler, "data_min_")  # not fitted in place (gudhi fits it in place)
    ref = G.DiagramScaler(use=True, scalers=[([0, 1], MinMaxScaler())]).fit_transform(X)
    for a, b in zip(out, ref):
        close(a, b)
    clamp = V.DiagramScaler(use=True, scalers=[([1], V.Clamping(maximum=0.0))])
    got = clamp.fit_transform([np.array([[-2.0, np.inf], [-1.5, -1.0]])])
    np.testing.assert_array_equal(got[0], [[-2.0, 0.0], [-1.5, -1.0]])


# ----------------------------------------------------------------------------------------------
# scikit-learn manners
# ----------------------------------------------------------------------------------------------
ALL = VECTORIZERS + ["DiagramSelector", "DiagramScaler"]


@pytest.mark.parametrize("name", ALL)
def test_clone_and_params_round_trip(name):
    est = getattr(V, name)()
    params = est.get_params()
    assert params.keys() == set(getattr(G, name)().get_params().keys())
    twin = clone(est)
    assert twin.get_params().keys() == params.keys()
    assert est.set_params(**params) is est


@pytest.mark.parametrize("name", ALL)
def test_fit_returns_self_and_leaves_parameters_untouched(name):
    est = getattr(V, name)()
    before = {k: repr(v) for k, v in est.get_params().items()}
    X = [d for d in random_diagrams(8) if len(d)]
    assert est.fit(X) is est
    after = est.get_params()
    for key, value in before.items():
        assert repr(after[key]) == value, key
    if name in ("Landscape", "Silhouette", "BettiCurve"):
        assert np.all(np.isnan(est.sample_range)) and np.all(np.isfinite(est.sample_range_))
    if name == "PersistenceImage":
        assert np.all(np.isnan(est.im_range)) and np.all(np.isfinite(est.im_range_))


@pytest.mark.parametrize("name", ["Landscape", "Silhouette", "PersistenceImage", "BettiCurve"])
def test_transform_before_fit_raises(name):
    with pytest.raises(NotFittedError):
        getattr(V, name)().transform([np.array([[0.0, 1.0]])])


def test_pipeline_with_a_classifier():
    rng = np.random.default_rng(0)
    X, y = [], []
    for i in range(60):
        label = i % 2
        m = 6
        b = -rng.random(m) * (1 + 2 * label)
        X.append(np.vstack([[-4.0, np.inf], np.column_stack([b, b * 0.2])]))
        y.append(label)
    ds = DiagramSet.from_list(X)
    for vec in [V.Landscape(), V.Silhouette(), V.PersistenceImage(), V.BettiCurve(),
                V.TopologicalVector()]:
        pipe = make_pipeline(V.DiagramSelector(use=True), vec,
                             RandomForestClassifier(n_estimators=10, random_state=0))
        pipe.fit(ds[:40], np.array(y[:40]))
        assert pipe.score(ds[40:], np.array(y[40:])) > 0.8


# ----------------------------------------------------------------------------------------------
# errors
# ----------------------------------------------------------------------------------------------
D = [np.array([[0.0, 1.0]])]


@pytest.mark.parametrize(
    "est, exc, match",
    [
        (V.Landscape(resolution=-1), ValueError, "resolution must be an int >= 1, got -1"),
        (V.Landscape(resolution=2.5), TypeError, "resolution must be an int"),
        (V.Landscape(num_landscapes=0), ValueError, "num_landscapes must be an int >= 1"),
        (V.Landscape(sample_range=[0.0, 1.0, 2.0]), ValueError, "sample_range must be a sequence of 2"),
        (V.Landscape(sample_range=[1.0, 0.0]), ValueError, "x_min <= x_max"),
        (V.Landscape(keep_endpoints="yes"), TypeError, "keep_endpoints must be True or False"),
        (V.Silhouette(resolution=0), ValueError, "resolution must be an int >= 1"),
        (V.Silhouette(sample_range="ab"), ValueError, "sample_range must be a sequence of 2"),
        (V.PersistenceImage(resolution=[20]), ValueError, r"resolution must be \[n_x, n_y\]"),
        (V.PersistenceImage(resolution=[20, -3]), ValueError, r"resolution\[1\] must be an int >= 1"),
        (V.PersistenceImage(bandwidth=0.0), ValueError, "bandwidth must be a finite number > 0"),
        (V.PersistenceImage(im_range=[0, 1]), ValueError, "im_range must be a sequence of 4"),
        (V.BettiCurve(resolution=-5), ValueError, "resolution must be an int >= 1"),
        (V.BettiCurve(predefined_grid=[0.0, 1.0]), ValueError, "predefined_grid must be a 1-D numpy"),
        (V.BettiCurve(predefined_grid=np.array([1.0, 0.0])), ValueError, "sorted increasingly"),
        (V.TopologicalVector(threshold=0), ValueError, "threshold must be an int >= 1 or -1"),
        (V.DiagramSelector(point_type="both"), ValueError, "point_type must be 'finite' or 'essential'"),
        (V.DiagramScaler(use=True, scalers=[MinMaxScaler()]), ValueError, "list of \\(coordinates, scaler\\)"),
        (V.DiagramScaler(use=True, scalers=[([2], MinMaxScaler())]), ValueError, "coordinates must be 0"),
    ],
)
def test_bad_parameters(est, exc, match):
    with pytest.raises(exc, match=match):
        est.fit(D)


@pytest.mark.parametrize("name", VECTORIZERS)
@pytest.mark.parametrize(
    "X, exc, match",
    [
        ([np.zeros((3, 3))], ValueError, r"diagram 0 must have shape \(m, 2\).*\(3, 3\)"),
        ([np.zeros((2, 2)), np.zeros(4)], ValueError, r"diagram 1 must have shape \(m, 2\)"),
        ([np.array([[0.0, np.nan]])], ValueError, "diagram 0 has the point .*nan"),
        ([np.array([[-np.inf, 1.0]])], ValueError, "births must be finite"),
        ("diagrams", TypeError, "X must be a DiagramSet or a list"),
        (None, TypeError, "X must be a DiagramSet or a list"),
        (np.zeros((4, 2)), ValueError, r"got an array of shape \(4, 2\)"),
        ([[["a", "b"]]], TypeError, "diagram 0 is not an array of numbers"),
    ],
)
def test_bad_diagrams(name, X, exc, match):
    with pytest.raises(exc, match=match):
        getattr(V, name)().fit_transform(X)


# ----------------------------------------------------------------------------------------------
# the C++ kernels: numpy stand-ins, thread counts, long image rows, argument checks
# ----------------------------------------------------------------------------------------------
needs_kernels = pytest.mark.skipif(V._KERNELS is None, reason="geodesic_tda._core is not built")
KERNEL_CASES = [("Landscape", {"num_landscapes": 3, "resolution": 31}),
                ("Landscape", {"sample_range": [np.nan, -5.0], "resolution": 6}),  # unsorted grid
                ("Silhouette", {"weight": weight_persistence}),
                ("PersistenceImage", {"bandwidth": 0.2, "weight": weight_pi, "resolution": [9, 40]})]


@needs_kernels
@pytest.mark.parametrize("name, params", KERNEL_CASES, ids=lambda x: x if isinstance(x, str) else "")
def test_numpy_kernels_agree_with_the_cpp_ones(monkeypatch, name, params):
    X = random_diagrams(21, k=30, max_points=40, essential=name == "PersistenceImage")
    est = getattr(V, name)(**params).fit(X)
    cpp = est.transform(X)
    monkeypatch.setattr(V, "_KERNELS", None)
    close(est.transform(X), cpp)
    close(est.transform(DiagramSet.from_list(X)), cpp)


@needs_kernels
def test_cpp_kernels_do_not_depend_on_the_thread_count():
    ds = DiagramSet.from_list(random_diagrams(22, k=600, max_points=30, empty_fraction=0.1))
    grid = np.linspace(-2.0, 3.0, 50)
    w = np.linspace(0.5, 2.0, ds.n_pairs)
    xs, ys = np.linspace(-2.0, 2.0, 12), np.linspace(0.0, 3.0, 17)
    runs = []
    for n_threads in (1, 2, 5):
        runs.append([V._KERNELS.landscapes(ds.pairs, ds.offsets, grid, 4, n_threads),
                     V._KERNELS.silhouettes(ds.pairs, ds.offsets, w, grid, n_threads),
                     V._KERNELS.persistence_images(ds.pairs, ds.offsets, w, xs, ys, 0.4, n_threads)])
    for run in runs[1:]:
        for a, b in zip(run, runs[0]):
            np.testing.assert_array_equal(a, b)


def test_persistence_image_with_long_rows_matches_gudhi():
    # rows far longer than the diagrams' spread, and a small bandwidth (values underflow)
    X = random_diagrams(23, k=6, max_points=15, empty_fraction=0.0)
    for params in [{"resolution": [300, 200]}, {"resolution": [120, 90], "bandwidth": 0.02}]:
        close(V.PersistenceImage(**params).fit_transform(X),
              gudhi_quiet(G.PersistenceImage(**params), X))


@needs_kernels
@pytest.mark.parametrize(
    "call, match",
    [
        (lambda K: K.landscapes(np.zeros((3, 3)), np.array([0, 3]), np.zeros(2), 1),
         r"pairs must have shape \(N, 2\).*\(3, 3\)"),
        (lambda K: K.landscapes(np.zeros((3, 2)), np.array([0, 2]), np.zeros(2), 1),
         "offsets\\[-1\\] must be the number of pairs 3, got 2"),
        (lambda K: K.landscapes(np.zeros((3, 2)), np.array([1, 3]), np.zeros(2), 1),
         "offsets\\[0\\] must be 0"),
        (lambda K: K.landscapes(np.zeros((3, 2)), np.array([0, 2, 1, 3]), np.zeros(2), 1),
         "offsets must be non-decreasing"),
        (lambda K: K.landscapes(np.zeros((3, 2)), np.array([0, 3]), np.array([1.0, 0.0]), 1),
         "grid must be non-decreasing"),
        (lambda K: K.landscapes(np.zeros((3, 2)), np.array([0, 3]), np.zeros(2), 0),
         "num_landscapes must be >= 1, got 0"),
        (lambda K: K.silhouettes(np.zeros((3, 2)), np.array([0, 3]), np.ones(2), np.zeros(2)),
         "weights must have one entry per pair"),
        (lambda K: K.silhouettes(np.zeros((3, 2)), np.array([0, 3]), np.ones(3),
                                 np.array([0.0, np.nan])), "grid contains nan at index 1"),
        (lambda K: K.persistence_images(np.zeros((3, 2)), np.array([0, 3]), np.ones(3),
                                        np.zeros((2, 2)), np.zeros(2), 1.0), "xs must be 1-D"),
        (lambda K: K.persistence_images(np.zeros((3, 2)), np.array([0, 3]), np.ones(3),
                                        np.zeros(2), np.zeros(2), -1.0),
         "bandwidth must be a finite number > 0"),
    ],
)
def test_cpp_kernels_check_their_arguments(call, match):
    with pytest.raises(ValueError, match=match):
        call(V._KERNELS)


@pytest.mark.parametrize("last", [V.TopologicalVector(threshold=3), V.DiagramSelector(use=True), V.Clamping(0.0, 1.0)])
def test_pipelines_ending_in_a_stateless_transformer_transform(last):
    # they learn nothing; scikit-learn must still count such a pipeline as fitted
    X = [np.array([[0.0, 1.0], [0.0, 10.0]]), np.array([[0.0, 2.0]])]
    first = V.Landscape(resolution=5) if isinstance(last, V.Clamping) else V.DiagramSelector(use=True)
    pipe = make_pipeline(first, last).fit(X)
    expected = last.transform(first.fit(X).transform(X))
    got = pipe.transform(X)
    if isinstance(last, V.DiagramSelector):
        assert all(np.array_equal(a, b) for a, b in zip(got, expected))
    else:
        np.testing.assert_array_equal(got, expected)
