"""Diagram pictures: the points where they are, the classes that never die on their own line."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure
from png_checks import check_png, non_background

import geodesic_tda as gt
from geodesic_tda.datasets import make_humanoid
from geodesic_tda.plotting import plot_diagram, plot_diagram_overlay, plot_diagrams, save_figure
from geodesic_tda.plotting.diagrams import INF_GAP


def _inf_row(ax):
    """The dashed row of the classes that never die: its height, and its place as a fraction
    of the axes' height."""
    (dashed,) = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    y = dashed.get_ydata()[0]
    lo, hi = ax.get_ylim()
    return y, (y - lo) / (hi - lo)


def test_plot_diagram_points_and_inf_line(tmp_path):
    dgm = np.array([[-3.0, np.inf], [-2.0, -1.0], [-1.5, -0.5]])
    ax = plot_diagram(dgm, title="x", label="D")
    (coll,) = ax.collections
    xy = coll.get_offsets()
    assert np.allclose(xy[1:], dgm[1:])
    assert xy[0, 0] == -3.0
    top, _ = _inf_row(ax)
    assert xy[0, 1] == top
    # the row is outside the finite values' range (-3 .. -0.5), a fixed fraction of it above
    assert top == pytest.approx(-0.5 + INF_GAP * 2.5)
    lo, hi = ax.get_ylim()
    assert lo < -3.0 + 1e-12 and hi > top
    img = check_png(save_figure(ax, tmp_path / "d.png"))
    assert non_background(img).mean() > 0.01


def test_inf_row_is_labelled_infinity_past_a_break():
    """The essential class cannot be read as a death value: its tick reads +inf, no number is
    written between the finite values and the row, the diagonal stops below it, and a break
    is drawn on the death axis in between."""
    dgm = np.array([[-3.0, np.inf], [-2.0, -1.0], [-1.5, -0.5]])
    ax = plot_diagram(dgm)
    top, _ = _inf_row(ax)
    ticks = ax.get_yticks()
    labels = [t.get_text() for t in ax.get_yticklabels()]
    assert labels[-1] == "$+\\infty$" and ticks[-1] == top
    numbers = ticks[:-1]
    assert numbers.size >= 3 and numbers.max() <= -0.5 + 0.05 * 2.5 + 1e-12
    for t, text in zip(numbers, labels[:-1]):  # the numbers are the tick values
        assert float(text.replace("\u2212", "-")) == pytest.approx(t)
    diagonal = max(ax.get_lines(), key=lambda ln: np.ptp(ln.get_xdata()))
    assert np.array_equal(diagonal.get_xdata(), diagonal.get_ydata()) and diagonal.get_ydata().max() < top
    breaks = [ln for ln in ax.get_lines() if not ln.get_clip_on()]
    assert len(breaks) == 4  # two strokes on each side of the frame
    for ln in breaks:
        assert -0.5 < ln.get_ydata().min() and ln.get_ydata().max() < top


def test_inf_row_at_the_same_place_in_every_figure():
    """The row's place does not depend on the values (it did: y = -0.84 in one figure, +0.26 in
    another, anywhere a death could be)."""
    rng = np.random.default_rng(0)
    places = []
    for scale, shift in ((1.0, 0.0), (0.01, -5.0), (300.0, 40.0)):
        b = -rng.uniform(0.1, 3.0, size=12)
        d = b + rng.uniform(0.0, 1.0, size=12) * (-b)
        dgm = np.vstack([[-3.5, np.inf], np.column_stack([b, d])]) * scale + shift
        dgm[0, 1] = np.inf
        places.append(_inf_row(plot_diagram(dgm))[1])
        pair = plot_diagram_overlay(dgm, dgm[1:] + 0.01 * scale)
        places.append(_inf_row(pair)[1])
    assert np.allclose(places, places[0])
    assert 0.8 < places[0] < 1.0  # near the top, above every finite point


def test_no_inf_row_without_essential_classes():
    ax = plot_diagram(np.array([[-2.0, -1.0], [-1.5, -0.2]]))
    assert not [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert "$+\\infty$" not in [t.get_text() for t in ax.get_yticklabels()]
    assert not [ln for ln in ax.get_lines() if not ln.get_clip_on()]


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
