"""Pictures of the stability experiments (:mod:`geodesic_tda.stability`): two diagrams
overlaid, the scatter of the bottleneck distance against the bound, and a two-panel figure
of both; drawn with matplotlib's object API (no ``pyplot``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validation import as_diagram
from ..stability import StabilityReport

__all__ = ["plot_diagram_overlay", "plot_bound_scatter", "stability_figure"]


def _new_axes(ax, figsize=(5.0, 5.0)):
    if ax is not None:
        return ax
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained").add_subplot()


def plot_diagram_overlay(
    diagram_1: Any, diagram_2: Any, *, labels: tuple[str, str] = ("$D_x$", "$D_y$"), ax=None, title=None
):
    """Two diagrams on one set of axes, with the diagonal; essential classes
    (death ``inf``) are drawn on a dashed line above the finite points.

    Returns the matplotlib ``Axes`` (of a new ``Figure`` when ``ax`` is None).

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.plotting import plot_diagram_overlay
    >>> ax = plot_diagram_overlay(np.array([[-2.0, np.inf], [-1.0, -0.5]]), np.array([[-2.1, np.inf]]))
    >>> len(ax.collections)
    2
    """
    a, b = as_diagram(diagram_1, "diagram_1"), as_diagram(diagram_2, "diagram_2")
    ax = _new_axes(ax)
    both = np.vstack([a, b])
    fin = both[np.isfinite(both)]
    lo, hi = (float(fin.min()), float(fin.max())) if fin.size else (-1.0, 0.0)
    if hi <= lo:
        hi = lo + 1.0
    pad = 0.05 * (hi - lo)
    top = hi + 4 * pad
    ax.plot([lo - pad, top], [lo - pad, top], color="0.6", lw=1, zorder=0)
    if np.isinf(both[:, 1]).any():
        ax.axhline(top, color="0.6", ls="--", lw=1, zorder=0)
        ax.text(1.01, top, "inf", transform=ax.get_yaxis_transform(), va="center", ha="left",
                color="0.4", fontsize=8)
    for d, lab, marker, colour in ((a, labels[0], "o", "tab:blue"), (b, labels[1], "x", "tab:red")):
        y = np.where(np.isinf(d[:, 1]), top, d[:, 1])
        style = {"facecolors": "none", "edgecolors": colour} if marker == "o" else {"c": colour}
        ax.scatter(d[:, 0], y, marker=marker, s=28, label=f"{lab} ({len(d)} points)", **style)
    ax.set_xlim(lo - pad, top + pad)
    ax.set_ylim(lo - pad, top + 2 * pad)
    ax.set_xlabel("birth")
    ax.set_ylabel("death")
    ax.set_aspect("equal")
    ax.legend(loc="lower right", fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def plot_bound_scatter(report: StabilityReport, *, ax=None, title=None, label=None):
    """Scatter of ``d_B`` against the bound, with the line ``y = x``.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.plotting import plot_bound_scatter
    >>> from geodesic_tda.stability import StabilityReport
    >>> r = StabilityReport("basepoints", np.array([[0, 1]]), np.array([0.5]), np.array([1.0]), np.array([0.7]))
    >>> ax = plot_bound_scatter(r)
    >>> ax.get_xlabel()
    'bound d(x, y)'
    """
    if not isinstance(report, StabilityReport):
        raise TypeError(f"report must be a StabilityReport, got {type(report).__name__}")
    ax = _new_axes(ax)
    top = float(max(report.bound.max(initial=0.0), report.distance.max(initial=0.0))) or 1.0
    ax.plot([0, 1.05 * top], [0, 1.05 * top], color="k", lw=1, label="$y = x$ (the bound)")
    s = report.summary()
    lab = label or f"{s['n_pairs']} pairs, median ratio {s['ratio_median']:.2f}"
    ax.scatter(report.bound, report.distance, s=12, alpha=0.6, label=lab)
    ax.set_xlim(0, 1.05 * top)
    ax.set_ylim(0, 1.05 * top)
    what = "d(x, y)" if report.kind == "basepoints" else "$\\|d_x - d'_x\\|_\\infty$"
    ax.set_xlabel(f"bound {what}")
    ax.set_ylabel("bottleneck distance $d_B$")
    ax.set_aspect("equal")
    ax.legend(loc="upper left", fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def stability_figure(report: StabilityReport, diagram_1: Any, diagram_2: Any, *, title=None, labels=("$D_x$", "$D_y$")):
    """A two-panel ``Figure``: the two diagrams of one pair overlaid, and the scatter."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10.0, 5.0), layout="constrained")
    left, right = fig.subplots(1, 2)
    plot_diagram_overlay(diagram_1, diagram_2, ax=left, labels=labels, title="one pair of diagrams")
    plot_bound_scatter(report, ax=right, title="bottleneck distance against the bound")
    if title:
        fig.suptitle(title)
    return fig
