"""Writing figures: :func:`save_figure`, atomic, in the format the file name says."""

from __future__ import annotations

import numbers
import os
from pathlib import Path

from .._io import atomic_write
from .._validation import describe as _describe

__all__ = ["save_figure", "image_format"]


def image_format(path: str | os.PathLike) -> str:
    """The image format :func:`save_figure` writes to ``path``: its suffix (``"png"``,
    ``"pdf"``, ``"svg"``...), ``"png"`` when there is none; a ``ValueError`` for a suffix
    matplotlib cannot write.

    Examples
    --------
    >>> from geodesic_tda.plotting import image_format
    >>> image_format("parts.PDF"), image_format("parts")
    ('pdf', 'png')
    """
    p = Path(path)
    fmt = p.suffix.lstrip(".").lower() or "png"
    from matplotlib.backend_bases import FigureCanvasBase

    supported = FigureCanvasBase.get_supported_filetypes()
    if fmt not in supported:
        raise ValueError(
            f"cannot write {str(p)!r}: unknown image format {fmt!r} (use one of {', '.join(sorted(supported))})"
        )
    return fmt


def save_figure(fig, path: str | os.PathLike, *, dpi: int = 120) -> Path:
    """Write a figure (or the figure of an ``Axes``) to ``path``, atomically.

    The format follows the suffix (``.png``, ``.pdf``, ``.svg``...), PNG when
    there is none. Returns the path.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from geodesic_tda.plotting import plot_diagram, save_figure
    >>> p = save_figure(plot_diagram(np.array([[-1.0, np.inf]])), pathlib.Path(tempfile.mkdtemp()) / "d.png")
    >>> p.read_bytes()[:8] == b"\\x89PNG\\r\\n\\x1a\\n"
    True
    """
    from matplotlib.figure import Figure

    figure = fig if isinstance(fig, Figure) else getattr(fig, "figure", None)
    if not isinstance(figure, Figure):
        raise TypeError(f"fig must be a matplotlib Figure or Axes, got {_describe(fig)}")
    if isinstance(dpi, bool) or not isinstance(dpi, numbers.Real) or not dpi > 0:
        raise ValueError(f"dpi must be a positive number, got {_describe(dpi)}")
    p = Path(path)
    fmt = image_format(p)
    return atomic_write(p, lambda fh: figure.savefig(fh, format=fmt, dpi=dpi))
