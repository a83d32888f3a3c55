"""What every command of the command line shares: the usage error and its parser, the
argument types, file checks, progress bars and the step clock.

A command module (``diagrams``, ``demo``, ...) has ``add_parser(sub, common)``, which
declares its options, and ``run(args, out)``, which does the work and returns the exit
status; ``geodesic_tda.cli.main`` turns a :class:`UsageError` (or a library input error)
into one line on stderr.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import time
from pathlib import Path

import numpy as np

__all__ = [
    "PROG",
    "UsageError",
    "Parser",
    "basepoint_list",
    "id_list",
    "int_at_least",
    "positive_int",
    "nonnegative_int",
    "nonnegative_float",
    "probability",
    "vertex_budget",
    "threads",
    "existing_file",
    "output_path",
    "progress",
    "Clock",
    "seconds",
    "load_mesh",
    "one_line",
]

PROG = "geodesic-tda"


class UsageError(Exception):
    """A mistake in the command line (exit status 2)."""


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are raised, so ``main`` prints them on one line."""

    def error(self, message: str):  # noqa: D102 - argparse's hook
        raise UsageError(f"{message} (see {self.prog} --help)")


# -- argument types -------------------------------------------------------------------------------


def basepoint_list(text: str) -> np.ndarray:
    """``"0,17,42"`` or ``"0-99,200"`` -> int64 array (ranges are inclusive)."""
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        m = re.fullmatch(r"(\d+)(?:-(\d+))?", part)
        if not m:
            raise argparse.ArgumentTypeError(
                f"must be comma-separated vertex indices such as 0,17,42 or a range 0-99, got {text!r}"
            )
        lo = int(m.group(1))
        hi = int(m.group(2)) if m.group(2) is not None else lo
        if hi < lo:
            raise argparse.ArgumentTypeError(f"range {part!r} is empty: write it low-high, e.g. 0-99")
        out.extend(range(lo, hi + 1))
    return np.asarray(out, dtype=np.int64)


def id_list(text: str) -> list[int]:
    """``"1-5,8"`` -> [1, 2, 3, 4, 5, 8] (mesh ids)."""
    try:
        return basepoint_list(text).tolist()
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"must be comma-separated mesh ids such as 1,2,5 or a range 1-10, got {text!r}") from None


def int_at_least(minimum: int):
    """An argparse type: an integer >= minimum."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {text!r}") from None
        if v < minimum:
            raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {text!r}")
        return v

    return parse


positive_int = int_at_least(1)
nonnegative_int = int_at_least(0)


def nonnegative_float(text: str) -> float:
    """An argparse type: a finite number >= 0."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number >= 0, got {text!r}") from None
    if not np.isfinite(v) or v < 0:
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return v


def probability(text: str) -> float:
    """An argparse type: a number in (0, 1)."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number in (0, 1), got {text!r}") from None
    if not 0.0 < v < 1.0:
        raise argparse.ArgumentTypeError(f"must be a number in (0, 1), got {text!r}")
    return v


def vertex_budget(text: str) -> int | float:
    """A count of vertices (an integer >= 1) or a fraction of the mesh's (a number in (0, 1])."""
    message = f"must be a vertex count >= 1 or a fraction in (0, 1], got {text!r}"
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(message) from None
    if v.is_integer() and v >= 1:
        return int(v)
    if 0.0 < v < 1.0:
        return v
    raise argparse.ArgumentTypeError(message)


def threads(text: str) -> int:
    """An argparse type: a thread count >= 1, or -1 for every core."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1 (or -1 for all cores), got {text!r}") from None
    if v < 1 and v != -1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1 (or -1 for all cores), got {text!r}")
    return v


# -- files ----------------------------------------------------------------------------------------


def existing_file(path: str, what: str) -> Path:
    """``path`` as a Path, or a :class:`UsageError` naming ``what`` when it is not a file."""
    p = Path(path)
    if not p.is_file():
        from .._validation import gz_hint

        raise UsageError(f"{what} not found: {path!r}{gz_hint(p)}")
    return p


def output_path(path: str, what: str) -> Path:
    """Check, before any long computation, that ``path`` can be written."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise UsageError(f"{what} {path!r} is a directory: give a file name")
    if not parent.is_dir():
        raise UsageError(f"cannot write {what} {path!r}: directory {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK):
        raise UsageError(f"cannot write {what} {path!r}: directory {str(parent)!r} is not writable")
    return p


def load_mesh(path: str):
    """The mesh at ``path`` (a :class:`UsageError` when there is no such file)."""
    from ..mesh import load_mesh as load

    return load(existing_file(path, "mesh file"))


# -- progress and time ----------------------------------------------------------------------------


def progress(args, **kwargs):
    """A tqdm bar on stderr, shown only on a terminal and without ``--quiet``."""
    from tqdm import tqdm

    quiet = getattr(args, "quiet", False) or not sys.stderr.isatty()
    return tqdm(disable=quiet, file=sys.stderr, leave=False, dynamic_ncols=True, **kwargs)


class Clock:
    """Times named steps: ``with clock.step(name) as s: ...`` then ``s.seconds``."""

    def __init__(self):
        self.steps: list[tuple[str, float]] = []

    def step(self, name: str):
        """A context manager timing one step called ``name``."""
        clock = self

        class _Step:
            def __enter__(self):
                self.t0 = time.perf_counter()
                return self

            def __exit__(self, exc_type, exc, tb):
                if exc_type is None:
                    dt = time.perf_counter() - self.t0
                    clock.steps.append((name, dt))
                    self.seconds = dt

        return _Step()


def seconds(t: float) -> str:
    """``t`` seconds as ``"12 ms"`` or ``"3.45 s"``."""
    return f"{t * 1000:.0f} ms" if t < 1 else f"{t:.2f} s"


def one_line(exc: BaseException) -> str:
    """An exception's message on one line (its type name when it has none)."""
    return " ".join(str(exc).split()) or type(exc).__name__
