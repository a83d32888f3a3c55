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
