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

__all__ = ["plot_diagram", "plot_diagrams", "diagram_frame", "death_heights", "new_2d_axes", "INF_GAP"]

# the row of the classes that never die sits this fraction of the finite values' range above
# the highest of them, past a break in the death axis
INF_GAP = 0.2
# margin around the finite values, as a fraction of their range
_PAD = 0.05


def new_2d_axes(ax, figsize=(5.0, 5.0)):
    """``ax`` checked to be 2-D, or the axes of a new ``Figure`` of ``figsize`` when None."""
    if ax is not None:
        if getattr(ax, "name", None) == "3d":
            raise TypeError("ax must be a 2-D matplotlib Axes, got a 3-D one")
        return ax
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained").add_subplot()


def diagram_frame(ax, diagrams: list[np.ndarray], *, color: Any = "0.55") -> float | None:
    """Set up a 2-D ``ax`` for persistence diagrams: limits from the finite values, the
    diagonal, and, when a class never dies, the row it is drawn on.

    The row (a dashed line) lies :data:`INF_GAP` of the finite values' range above the
    highest of them, past a break drawn on the death axis; its tick reads ``+inf`` and no
    number is written past the break, so a point on it cannot be read as a death value. It
    sits at the same place in every figure (relative to the axes).

    Parameters
    ----------
    ax : matplotlib Axes
    diagrams : list of (m, 2) float arrays
        (birth, death) pairs, checked as :func:`plot_diagram` checks them.
    color : matplotlib colour, default "0.55"
        Of the diagonal, the row and the break.

    Returns
    -------
    float or None
        The height of the row in data coordinates (give it to :func:`death_heights`), or
        None when every class dies.
    """
    from matplotlib.transforms import blended_transform_factory

    allp = np.concatenate(diagrams) if diagrams else np.empty((0, 2))
    fin = allp[np.isfinite(allp)]
    lo, hi = (float(fin.min()), float(fin.max())) if fin.size else (-1.0, 0.0)
    if hi <= lo:
        lo, hi = lo - 0.5, hi + 0.5
    span = hi - lo
    pad = _PAD * span
    has_inf = bool(np.isinf(allp[:, 1]).any())
    y_inf = hi + INF_GAP * span if has_inf else None
    top = (y_inf if has_inf else hi) + pad
    ax.plot([lo - pad, hi + pad], [lo - pad, hi + pad], color=color, lw=1, zorder=0)
    ax.set_xlim(lo - pad, top)
    ax.set_ylim(lo - pad, top)
    ax.set_aspect("equal")
    ax.set_xlabel("birth")
    ax.set_ylabel("death")
    if has_inf:
        ax.axhline(y_inf, color=color, ls="--", lw=1, zorder=0)
        ticks = [t for t in ax.yaxis.get_major_locator().tick_values(lo - pad, hi + pad) if lo - pad <= t <= hi + pad]
        from matplotlib import rcParams

        minus = "\u2212" if rcParams["axes.unicode_minus"] else "-"
        ax.set_yticks(ticks + [y_inf], [f"{t:g}".replace("-", minus) for t in ticks] + ["$+\\infty$"])
        # the break: two short slanted strokes across each side of the frame, between the
        # finite values and the row
        cut = hi + pad + 0.5 * (y_inf - hi - pad)
        h = 0.25 * (y_inf - hi - pad)
        edges = blended_transform_factory(ax.transAxes, ax.transData)
        for x in (0.0, 1.0):
            for dy in (-0.35 * h, 0.35 * h):
                ax.plot([x - 0.02, x + 0.02], [cut + dy - 0.5 * h, cut + dy + 0.5 * h], transform=edges,
                        color=color, lw=1, clip_on=False, zorder=3)
    return y_inf


def death_heights(diagram: np.ndarray, y_inf: float | None) -> np.ndarray:
    """The height at which each point of ``diagram`` is drawn: its death, or the row
    ``y_inf`` of :func:`diagram_frame` for a class that never dies."""
    d = diagram[:, 1]
    return d if y_inf is None else np.where(np.isinf(d), y_inf, d)


def _draw_diagrams(ax, diagrams: list[np.ndarray], names: list[str | None], colours, title, size):
    y_inf = diagram_frame(ax, diagrams)
    for d, name, colour in zip(diagrams, names, colours):
        ax.scatter(d[:, 0], death_heights(d, y_inf), s=size, color=colour, alpha=0.8, edgecolors="none",
                   label=name, zorder=2)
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

    Points that never die (death ``inf``) are drawn on a dashed row whose tick reads
    ``+inf``, past a break in the death axis above the finite points (see
    :func:`diagram_frame`).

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
    ax = new_2d_axes(ax, figsize)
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
    ax = new_2d_axes(ax, figsize)
    return _draw_diagrams(ax, arrays, names, colours, title, size)
