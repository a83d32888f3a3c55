"""Pictures of the stability experiments (:mod:`geodesic_tda.stability`): two diagrams
overlaid, the scatter of the bottleneck distance against the bound, and a two-panel figure
of both; drawn with matplotlib's object API (no ``pyplot``).
"""

from __future__ import annotations

from typing import Any

from .._validation import as_diagram
from ..stability import StabilityReport
from .diagrams import death_heights, diagram_frame, new_2d_axes

__all__ = ["plot_diagram_overlay", "plot_bound_scatter", "stability_figure", "experiment_name", "EXPERIMENTS"]


# what each kind of StabilityReport compares
EXPERIMENTS = {
    "basepoints": "two basepoints x, y of one mesh",
    "shapes": "one basepoint x on two shapes",
    "remesh": "one basepoint x on a mesh and its remeshed copy",
}


def experiment_name(report: StabilityReport) -> str:
    """What the pairs of ``report`` are, in words (from its ``kind``)."""
    return EXPERIMENTS.get(report.kind, report.kind)


def plot_diagram_overlay(
    diagram_1: Any, diagram_2: Any, *, labels: tuple[str, str] = ("$D_x$", "$D_y$"), ax=None, title=None
):
    """Two diagrams on one set of axes, with the diagonal; essential classes (death
    ``inf``) are drawn on a row whose tick reads ``+inf``, past a break in the death axis
    (as in :func:`~geodesic_tda.plotting.plot_diagram`).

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
    ax = new_2d_axes(ax)
    y_inf = diagram_frame(ax, [a, b], color="0.6")
    for d, lab, marker, colour in ((a, labels[0], "o", "tab:blue"), (b, labels[1], "x", "tab:red")):
        style = {"facecolors": "none", "edgecolors": colour} if marker == "o" else {"c": colour}
        ax.scatter(d[:, 0], death_heights(d, y_inf), marker=marker, s=28, label=f"{lab} ({len(d)} point{'s' if len(d) != 1 else ''})", **style)
    ax.legend(loc="lower right", fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def plot_bound_scatter(report: StabilityReport, *, ax=None, title=None, label=None, experiment=None):
    """Scatter of ``d_B`` against the bound, with the line ``y = x``.

    The title says which experiment the pairs come from: ``title`` if given, else
    ``experiment`` (by default :func:`experiment_name` of the report's ``kind``).

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.plotting import plot_bound_scatter
    >>> from geodesic_tda.stability import StabilityReport
    >>> r = StabilityReport("basepoints", np.array([[0, 1]]), np.array([0.5]), np.array([1.0]), np.array([0.7]))
    >>> ax = plot_bound_scatter(r)
    >>> ax.get_xlabel(), ax.get_title()
    ('bound d(x, y)', 'two basepoints x, y of one mesh: $d_B$ against the bound')
    """
    if not isinstance(report, StabilityReport):
        raise TypeError(f"report must be a StabilityReport, got {type(report).__name__}")
    ax = new_2d_axes(ax)
    top = float(max(report.bound.max(initial=0.0), report.distance.max(initial=0.0))) or 1.0
    ax.plot([0, 1.05 * top], [0, 1.05 * top], color="k", lw=1, label="$y = x$ (the bound)")
    s = report.summary()
    ratio = (f"median ratio {s['ratio_median']:.2f}" if s["n_positive_bound"] else "no positive bound")
    lab = label or f"{s['n_pairs']} pair{'s' if s['n_pairs'] != 1 else ''}, {ratio}"
    ax.scatter(report.bound, report.distance, s=12, alpha=0.6, label=lab)
    ax.set_xlim(0, 1.05 * top)
    ax.set_ylim(0, 1.05 * top)
    what = "d(x, y)" if report.kind == "basepoints" else "$\\|d_x - d'_x\\|_\\infty$"
    ax.set_xlabel(f"bound {what}")
    ax.set_ylabel("bottleneck distance $d_B$")
    ax.set_aspect("equal")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title or f"{experiment or experiment_name(report)}: $d_B$ against the bound", fontsize=10)
    return ax


def stability_figure(report: StabilityReport, diagram_1: Any, diagram_2: Any, *, title=None,
                     labels=("$D_x$", "$D_y$"), experiment=None):
    """A two-panel ``Figure``: the two diagrams of one pair overlaid, and the scatter of
    every pair (titled with ``experiment``, by default :func:`experiment_name`)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10.0, 5.0), layout="constrained")
    left, right = fig.subplots(1, 2)
    plot_diagram_overlay(diagram_1, diagram_2, ax=left, labels=labels, title="one pair of diagrams")
    plot_bound_scatter(report, ax=right, experiment=experiment)
    if title:
        fig.suptitle(title)
    return fig
