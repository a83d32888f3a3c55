"""Preprocessing (DiagramSelector, DiagramScaler, Clamping) against GUDHI, and pipelines ending in
a stateless transformer."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import MinMaxScaler
from vectorize_helpers import close, random_diagrams

from geodesic_tda import DiagramSet
from geodesic_tda import vectorize as V

G = pytest.importorskip("gudhi.representations")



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
