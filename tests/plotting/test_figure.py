"""save_figure: formats, atomic writes, errors."""

from __future__ import annotations

import os

import numpy as np
import pytest
from png_checks import PNG_MAGIC

from geodesic_tda.plotting import plot_diagram, save_figure


def test_save_figure_formats_and_errors(tmp_path):
    ax = plot_diagram(np.array([[-1.0, np.inf]]))
    p = save_figure(ax.figure, tmp_path / "d.svg")
    assert p.read_bytes().lstrip().startswith(b"<?xml")
    p = save_figure(ax, tmp_path / "noext")
    assert p.read_bytes()[:8] == PNG_MAGIC
    with pytest.raises(TypeError, match="fig must be a matplotlib Figure or Axes"):
        save_figure("fig", tmp_path / "x.png")
    with pytest.raises(ValueError, match="unknown image format 'xyz'"):
        save_figure(ax, tmp_path / "x.xyz")
    with pytest.raises(ValueError, match="dpi must be a positive number"):
        save_figure(ax, tmp_path / "x.png", dpi=0)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        save_figure(ax, tmp_path / "missing" / "x.png")
    assert sorted(os.listdir(tmp_path)) == ["d.svg", "noext"]
