"""Vectorizers against gudhi.representations: random, larger, empty diagrams, infinite points."""

from __future__ import annotations

import numpy as np
import pytest
from vectorize_helpers import (
    VECTORIZERS,
    close,
    gudhi_quiet,
    random_diagrams,
    weight_persistence,
    weight_pi,
)

from geodesic_tda import DiagramSet
from geodesic_tda import vectorize as V

G = pytest.importorskip("gudhi.representations")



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
    want = gudhi_quiet(ref, Y, "transform")
    if name in ("Landscape", "Silhouette") and np.isnan(want).any():
        # GUDHI 3.9 (the oldest the project allows) learns a NaN sample range from no points
        # and answers NaN; later versions, and ours, evaluate on that empty range: zeros
        want = np.zeros_like(want)
    close(est.transform(Y), want)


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

