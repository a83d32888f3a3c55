"""Diagram pictures: the points where they are, the classes that never die on their own line."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure
from png_checks import check_png, non_background

import geodesic_tda as gt
from geodesic_tda.datasets import make_humanoid
from geodesic_tda.plotting import plot_diagram, plot_diagrams, save_figure


def test_plot_diagram_points_and_inf_line(tmp_path):
    dgm = np.array([[-3.0, np.inf], [-2.0, -1.0], [-1.5, -0.5]])
    ax = plot_diagram(dgm, title="x", label="D")
    (coll,) = ax.collections
    xy = coll.get_offsets()
    assert np.allclose(xy[1:], dgm[1:])
    assert xy[0, 0] == -3.0
    top = xy[0, 1]
    assert top > -0.5  # the inf point sits above every finite point
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert len(dashed) == 1 and np.allclose(dashed[0].get_ydata(), top)
    assert any(t.get_text() == "inf" for t in ax.texts)
    lo, hi = ax.get_ylim()
    assert lo < -3.0 + 1e-12 and hi > top
    img = check_png(save_figure(ax, tmp_path / "d.png"))
    assert non_background(img).mean() > 0.01


def test_plot_diagram_finite_and_empty():
    ax = plot_diagram(np.array([[-2.0, -1.0]]))
    assert not [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    ax = plot_diagram(np.empty((0, 2)))
    assert len(ax.collections) == 1


def test_plot_diagrams_overlay():
    ds = gt.geodesic_diagrams(make_humanoid(1500, seed=1, return_labels=False), basepoints=[0, 10, 20])
    ax = plot_diagrams(ds, title="three")
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["x = 0", "x = 10", "x = 20"]
    assert len(ax.collections) == 3
    ax = plot_diagrams(ds.to_list(), labels=["a", "b", "c"])
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["a", "b", "c"]
    many = plot_diagrams([np.array([[-1.0, -0.5]])] * 12)
    assert many.get_legend() is None


@pytest.mark.parametrize(
    "call, exc, match",
    [
        (lambda: plot_diagram(np.zeros((3, 3))), ValueError, r"diagram must be an \(m, 2\) array"),
        (lambda: plot_diagram(np.array([[np.nan, 1.0]])), ValueError, "diagram contains NaN"),
        (lambda: plot_diagram(np.array([[-1.0, -np.inf]])), ValueError, "diagram has a death at -inf"),
        (lambda: plot_diagram(np.array([[-np.inf, 0.0]])), ValueError, "diagram has an infinite birth"),
        (lambda: plot_diagram([["a", "b"]]), TypeError, "diagram must be an"),
        (lambda: plot_diagrams([]), ValueError, "diagrams is empty"),
        (lambda: plot_diagrams("abc"), TypeError, "diagrams must be a DiagramSet or a list"),
        (lambda: plot_diagrams([np.zeros((1, 2))], labels=["a", "b"]), ValueError, "labels must be a sequence of 1 strings"),
        (lambda: plot_diagram(np.zeros((1, 2)), ax=Figure().add_subplot(projection="3d")), TypeError, "2-D matplotlib Axes"),
    ],
)
def test_plot_diagram_errors(call, exc, match):
    with pytest.raises(exc, match=match):
        call()
