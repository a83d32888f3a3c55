"""scikit-learn manners of the vectorizers (clone, params, fit, pipelines) and their errors."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.ensemble import RandomForestClassifier
from sklearn.exceptions import NotFittedError
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import MinMaxScaler
from vectorize_helpers import VECTORIZERS, random_diagrams

from geodesic_tda import DiagramSet
from geodesic_tda import vectorize as V

G = pytest.importorskip("gudhi.representations")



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

