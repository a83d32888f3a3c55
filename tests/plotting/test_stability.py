"""Pictures of the stability experiments: the overlay, the scatter, the two-panel figure."""

import numpy as np
import pytest

from geodesic_tda.plotting import (
    plot_bound_scatter,
    plot_diagram_overlay,
    save_figure,
    stability_figure,
)
from geodesic_tda.stability import StabilityReport


def test_pictures(tmp_path):
    a = np.array([[-2.0, np.inf], [-1.0, -0.5], [-1.5, -1.4]])
    b = np.array([[-2.2, np.inf], [-1.1, -0.4]])
    ax = plot_diagram_overlay(a, b)
    offsets = [c.get_offsets() for c in ax.collections]
    assert [len(o) for o in offsets] == [3, 2]
    assert np.isfinite(np.asarray(offsets[0])).all()  # inf drawn on the top line
    rep = StabilityReport("shapes", np.array([[0, 0], [1, 1]]), np.array([0.1, 0.2]), np.array([0.2, 0.2]),
                          np.array([0.2, 0.2]))
    ax = plot_bound_scatter(rep)
    assert len(ax.lines) == 1 and np.array_equal(ax.lines[0].get_xdata(), ax.lines[0].get_ydata())
    fig = stability_figure(rep, a, b, title="t")
    path = save_figure(fig, tmp_path / "f.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["f.png"]  # no temporary left behind
    with pytest.raises(TypeError, match="report must be a StabilityReport"):
        plot_bound_scatter({"distance": []})
    with pytest.raises(FileNotFoundError, match="does not exist"):
        save_figure(fig, tmp_path / "missing" / "f.png")


def test_scatter_title_names_the_experiment():
    pairs, d, b = np.array([[0, 0], [1, 1]]), np.array([0.1, 0.2]), np.array([0.2, 0.2])
    shapes = StabilityReport("shapes", pairs, d, b, b)
    nearby = StabilityReport("basepoints", np.array([[0, 1], [1, 2]]), d, b, b)
    assert plot_bound_scatter(shapes).get_title() == "one basepoint x on two shapes: $d_B$ against the bound"
    assert plot_bound_scatter(nearby).get_title().startswith("two basepoints x, y of one mesh")
    assert plot_bound_scatter(nearby, experiment="pairs at distances up to 0.5").get_title() == \
        "pairs at distances up to 0.5: $d_B$ against the bound"
    assert plot_bound_scatter(nearby, title="mine").get_title() == "mine"
    fig = stability_figure(nearby, np.array([[-1.0, np.inf]]), np.array([[-1.1, np.inf]]),
                           experiment="mesh-edge neighbours")
    assert fig.axes[1].get_title() == "mesh-edge neighbours: $d_B$ against the bound"
    # no positive bound: the legend says so rather than "median ratio nan"
    zero = StabilityReport("basepoints", np.array([[0, 0]]), np.array([0.0]), np.array([0.0]), np.array([0.0]))
    texts = [t.get_text() for t in plot_bound_scatter(zero).get_legend().get_texts()]
    assert texts[1] == "1 pair, no positive bound" and "nan" not in " ".join(texts)


def test_overlay_draws_the_essential_classes_on_the_inf_row():
    a = np.array([[-2.0, np.inf], [-1.0, -0.5]])
    b = np.array([[-2.2, np.inf]])
    ax = plot_diagram_overlay(a, b)
    (row,) = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    y = row.get_ydata()[0]
    assert ax.collections[0].get_offsets()[0, 1] == y and ax.collections[1].get_offsets()[0, 1] == y
    assert [t.get_text() for t in ax.get_yticklabels()][-1] == "$+\\infty$"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["$D_x$ (2 points)", "$D_y$ (1 point)"]
