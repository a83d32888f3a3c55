"""Persistence diagrams: birth against death, the diagonal, and the classes that never die.

Drawn with matplotlib's object API (no ``pyplot``), so it runs headless.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .._validation import as_diagram
from .._validation import describe as _describe
from ..diagrams import DiagramSet

__all__ = ["plot_diagram", "plot_diagrams"]

def _new_2d_axes(ax, figsize):
    if ax is not None:
        if getattr(ax, "name", None) == "3d":
            raise TypeError("ax must be a 2-D matplotlib Axes, got a 3-D one")
        return ax
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained").add_subplot()


def _draw_diagrams(ax, diagrams: list[np.ndarray], names: list[str | None], colours, title, size):
    allp = np.concatenate(diagrams) if diagrams else np.empty((0, 2))
    fin = allp[np.isfinite(allp)]
    lo, hi = (float(fin.min()), float(fin.max())) if fin.size else (-1.0, 0.0)
    if hi <= lo:
        lo, hi = lo - 0.5, hi + 0.5
    pad = 0.05 * (hi - lo)
    has_inf = bool(np.isinf(allp[:, 1]).any())
    top = hi + 3 * pad if has_inf else hi
    ax.plot([lo - pad, top + pad], [lo - pad, top + pad], color="0.55", lw=1, zorder=0)
    if has_inf:
        ax.axhline(top, color="0.55", ls="--", lw=1, zorder=0)
        ax.text(0.01, top, "inf", transform=ax.get_yaxis_transform(), va="bottom", ha="left",
                color="0.35", fontsize=9)
    for d, name, colour in zip(diagrams, names, colours):
        y = np.where(np.isinf(d[:, 1]), top, d[:, 1])
        ax.scatter(d[:, 0], y, s=size, color=colour, alpha=0.8, edgecolors="none", label=name, zorder=2)
    ax.set_xlim(lo - pad, top + pad)
    ax.set_ylim(lo - pad, top + 2 * pad)
    ax.set_aspect("equal")
    ax.set_xlabel("birth")
    ax.set_ylabel("death")
    if any(n is not None for n in names):
        ax.legend(loc="lower right", fontsize=8, markerscale=1.5)
    if title:
        ax.set_title(title)
    return ax


def plot_diagram(
    diagram: Any,
    ax=None,
    *,
    title: str | None = None,
    label: str | None = None,
    color: Any = "tab:blue",
    size: float = 20.0,
    figsize: tuple[float, float] = (5.0, 5.0),
):
    """Draw one persistence diagram: death against birth, with the diagonal.

    Points that never die (death ``inf``) are drawn on a dashed line marked
    ``inf`` above the finite points.

    Parameters
    ----------
    diagram : array_like, shape (m, 2)
        (birth, death) pairs; deaths may be ``inf``.
    ax : matplotlib Axes, optional
        By default a new ``Figure`` with one axes.
    title, label : str, optional
        Axes title; legend entry for the points.
    color : matplotlib colour, default "tab:blue"
    size : float, default 20
        Marker area.
    figsize : (float, float)
        Size of the new figure when ``ax`` is None.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.plotting import plot_diagram
    >>> ax = plot_diagram(np.array([[-2.0, np.inf], [-1.5, -1.0]]), title="x = 0")
    >>> ax.get_xlabel(), ax.get_ylabel()
    ('birth', 'death')
    """
    d = as_diagram(diagram, "diagram")
    ax = _new_2d_axes(ax, figsize)
    return _draw_diagrams(ax, [d], [label], [color], title, size)


def plot_diagrams(
    diagrams: Any,
    labels: Sequence[str] | None = None,
    ax=None,
    *,
    title: str | None = None,
    size: float = 16.0,
    figsize: tuple[float, float] = (5.0, 5.0),
):
    """Overlay several persistence diagrams on one set of axes, one colour each.

    Parameters
    ----------
    diagrams : DiagramSet or sequence of (m_i, 2) arrays
    labels : sequence of str, optional
        Legend entries, one per diagram. By default, for up to 10 diagrams,
        ``"x = <basepoint>"`` for a :class:`~geodesic_tda.DiagramSet` and
        ``"diagram <i>"`` for a list; beyond 10 diagrams, no legend.
    ax : matplotlib Axes, optional
    title : str, optional
    size : float, default 16
        Marker area.
    figsize : (float, float)

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda import DiagramSet
    >>> from geodesic_tda.plotting import plot_diagrams
    >>> ds = DiagramSet.from_list([[[-2.0, np.inf]], [[-1.0, np.inf], [-0.8, -0.2]]], basepoints=[4, 9])
    >>> ax = plot_diagrams(ds)
    >>> [t.get_text() for t in ax.get_legend().get_texts()]
    ['x = 4', 'x = 9']
    """
    if isinstance(diagrams, DiagramSet):
        arrays = [as_diagram(d, f"diagrams[{i}]") for i, d in enumerate(diagrams)]
        default = [f"x = {b}" for b in diagrams.basepoints.tolist()]
    elif isinstance(diagrams, (str, bytes)) or not isinstance(diagrams, (Sequence, np.ndarray)):
        raise TypeError(f"diagrams must be a DiagramSet or a list of (m, 2) arrays, got {_describe(diagrams)}")
    else:
        arrays = [as_diagram(d, f"diagrams[{i}]") for i, d in enumerate(diagrams)]
        default = [f"diagram {i}" for i in range(len(arrays))]
    if not arrays:
        raise ValueError("diagrams is empty: give at least one diagram")
    if labels is None:
        names = default if len(arrays) <= 10 else [None] * len(arrays)
    else:
        if isinstance(labels, str) or not isinstance(labels, Sequence) or len(labels) != len(arrays):
            raise ValueError(
                f"labels must be a sequence of {len(arrays)} strings (one per diagram), got {_describe(labels)}"
            )
        names = [str(x) for x in labels]
    if len(arrays) <= 10:
        from matplotlib import colormaps

        colours = list(colormaps["tab10"].colors)[: len(arrays)]
    else:
        from matplotlib import colormaps

        colours = list(colormaps["viridis"](np.linspace(0, 1, len(arrays))))
    ax = _new_2d_axes(ax, figsize)
    return _draw_diagrams(ax, arrays, names, colours, title, size)
