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
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "PROG",
    "UsageError",
    "Parser",
    "IndexList",
    "MAX_THREADS",
    "basepoint_list",
    "id_list",
    "int_at_least",
    "positive_int",
    "count_or_all",
    "nonnegative_int",
    "nonnegative_float",
    "number_in_unit",
    "probability",
    "unit_float",
    "vertex_budget",
    "threads",
    "existing_file",
    "output_path",
    "distinct_files",
    "figure_path",
    "output_dir",
    "is_terminal",
    "progress",
    "live_progress",
    "working",
    "Printer",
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


@dataclass(frozen=True)
class IndexList:
    """Indices as written on the command line, ``"0,17,42"`` or ``"0-99,200"``: the inclusive
    ranges, kept unexpanded until they are checked against what they index (so that
    ``0-50000000`` of a 6-vertex mesh is refused at once, and ``99999999999999999999999`` is
    just a number out of range)."""

    text: str
    ranges: tuple[tuple[int, int], ...]

    @property
    def count(self) -> int:
        """How many indices, repeats included."""
        return sum(hi - lo + 1 for lo, hi in self.ranges)

    def first_at_least(self, n: int) -> int | None:
        """The first index, in the order written, that is ``>= n`` (None if there is none)."""
        for lo, hi in self.ranges:
            if hi >= n:
                return max(lo, n)
        return None

    def indices(self) -> np.ndarray:
        """The indices, expanded in the order written (int64; check them against their range
        with :meth:`first_at_least` first)."""
        if not self.ranges:
            return np.empty(0, dtype=np.int64)
        return np.concatenate([np.arange(lo, hi + 1, dtype=np.int64) for lo, hi in self.ranges])


def basepoint_list(text: str) -> IndexList:
    """``"0,17,42"`` or ``"0-99,200"`` -> an :class:`IndexList` (ranges are inclusive)."""
    ranges: list[tuple[int, int]] = []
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
        ranges.append((lo, hi))
    return IndexList(text, tuple(ranges))


# a list of mesh ids longer than this is a typo (a PSB category has 20 meshes)
_MAX_IDS = 100_000


def id_list(text: str) -> list[int]:
    """``"1-5,8"`` -> [1, 2, 3, 4, 5, 8] (mesh ids; at most 100000 of them)."""
    try:
        ids = basepoint_list(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"must be comma-separated mesh ids such as 1,2,5 or a range 1-10, got {text!r}") from None
    if ids.count > _MAX_IDS:
        raise argparse.ArgumentTypeError(
            f"{text!r} names {ids.count} meshes, more than {_MAX_IDS}: give the ids of meshes that exist, e.g. 1-20"
        )
    return ids.indices().tolist()


def int_at_least(minimum: int, maximum: int | None = None):
    """An argparse type: an integer >= minimum (and <= maximum, when given)."""
    expected = f">= {minimum}" if maximum is None else f"from {minimum} to {maximum}"

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer {expected}, got {text!r}") from None
        if v < minimum or (maximum is not None and v > maximum):
            raise argparse.ArgumentTypeError(f"must be an integer {expected}, got {text!r}")
        return v

    return parse


positive_int = int_at_least(1)


def count_or_all(text: str):
    """An argparse type: an integer >= 1, or ``all`` (returned as the string ``"all"``)."""
    if text.strip().lower() == "all":
        return "all"
    try:
        return positive_int(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1 or 'all', got {text!r}") from None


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


def degrees(text: str) -> float:
    """An argparse type: an angle in degrees, in [0, 180)."""
    v = nonnegative_float(text)
    if not v < 180:
        raise argparse.ArgumentTypeError(f"must be an angle in degrees in [0, 180), got {text!r}")
    return v


def number_in_unit(*, closed: bool):
    """An argparse type: a number in (0, 1), or in (0, 1] when ``closed``."""
    expected = "(0, 1]" if closed else "(0, 1)"

    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a number in {expected}, got {text!r}") from None
        if not (0.0 < v <= 1.0 if closed else 0.0 < v < 1.0):
            raise argparse.ArgumentTypeError(f"must be a number in {expected}, got {text!r}")
        return v

    return parse


#: a number in (0, 1)
probability = number_in_unit(closed=False)
#: a number in (0, 1]
unit_float = number_in_unit(closed=True)


def vertex_budget(text: str) -> int | float:
    """A count of vertices, written as an integer (``500``: an int >= 1), or a fraction of the
    mesh's, written with a point or an exponent (``0.1``, ``1.0``: a float in (0, 1])."""
    message = (f"must be a vertex count >= 1 (an integer such as 500) or a fraction in (0, 1] "
               f"(such as 0.1, or 1.0 for every vertex), got {text!r}")
    if re.fullmatch(r"\s*\+?\d+\s*", text):
        v = int(text)
        if v < 1:
            raise argparse.ArgumentTypeError(message)
        return v
    try:
        f = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(message) from None
    if not 0.0 < f <= 1.0:
        raise argparse.ArgumentTypeError(message)
    return f


# more threads than this is a typo, not a machine (the engine would start that many)
MAX_THREADS = 1024


def threads(text: str) -> int:
    """An argparse type: a thread count from 1 to :data:`MAX_THREADS`, or -1 for every core."""
    message = f"must be an integer from 1 to {MAX_THREADS} (or -1 for all cores), got {text!r}"
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(message) from None
    if not (1 <= v <= MAX_THREADS or v == -1):
        raise argparse.ArgumentTypeError(message)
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


def distinct_files(outputs, inputs) -> None:
    """A :class:`UsageError` when an output file is one of the inputs or another output (a run
    must not overwrite what it reads); both are ``(what, Path or None)`` pairs."""
    read = {}
    for what, p in inputs:
        if p is not None:
            read.setdefault(p.resolve(), (what, p))
    written = {}
    for what, p in outputs:
        if p is None:
            continue
        key = p.resolve()
        if key in written:
            raise UsageError(f"{what} {str(p)!r} is also the {written[key]}: give each output its own file")
        if key in read:
            raise UsageError(f"{what} {str(p)!r} is the {read[key][0]} {str(read[key][1])!r}: writing it "
                             "would overwrite an input")
        written[key] = what


def figure_path(path: str, what: str) -> Path:
    """:func:`output_path`, and a picture format matplotlib writes (from the suffix)."""
    from ..plotting import image_format

    p = output_path(path, what)
    try:
        image_format(p)
    except ValueError as exc:
        raise UsageError(f"{what}: {exc}") from None
    return p


def output_dir(path: str, what: str) -> Path:
    """Check, before any long computation, that the folder ``path`` exists and is writable or
    can be made (its nearest existing parent is a writable folder); nothing is created."""
    p = Path(path)
    if p.exists():
        if not p.is_dir():
            raise UsageError(f"{what} {path!r} exists and is not a directory")
        if not os.access(p, os.W_OK):
            raise UsageError(f"{what} {path!r} is not writable")
        return p
    parent = p.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK):
        raise UsageError(f"cannot make {what} {path!r}: {str(parent)!r} is not a writable directory")
    return p


def load_mesh(path: str):
    """The mesh at ``path`` (a :class:`UsageError` when there is no such file or it holds a
    number too large for a 64-bit integer)."""
    from ..mesh import load_mesh as load

    p = existing_file(path, "mesh file")
    try:
        return load(p)
    except OverflowError:  # numpy refusing an integer such as 2**64
        raise UsageError(
            f"mesh file {str(path)!r} holds an integer too large for 64 bits (a face index must be "
            "below the number of vertices)"
        ) from None


# -- progress and time ----------------------------------------------------------------------------


def is_terminal() -> bool:
    """Whether stderr is a terminal (progress bars are drawn only there)."""
    return sys.stderr.isatty()


def _bars_off(args) -> bool:
    return getattr(args, "quiet", False) or not is_terminal()


def progress(args, **kwargs):
    """A tqdm bar on stderr, shown only on a terminal and without ``--quiet``."""
    from tqdm import tqdm

    return tqdm(disable=_bars_off(args), file=sys.stderr, leave=False, dynamic_ncols=True, **kwargs)


@contextmanager
def _ticking(bar, every: float):
    """Redraw ``bar`` every ``every`` seconds (its clock runs while a step blocks), then close it."""
    stop = threading.Event()

    def tick():
        while not stop.wait(every):
            bar.refresh()

    ticker = threading.Thread(target=tick, daemon=True)
    ticker.start()
    try:
        yield bar
    finally:
        stop.set()
        ticker.join()
        bar.close()


@contextmanager
def live_progress(args, *, every: float = 0.5, **kwargs):
    """A counting bar (:func:`progress`) redrawn every ``every`` seconds, for steps that each
    take a while (signing a mesh): its clock keeps running between updates."""
    bar = progress(args, **kwargs)
    if bar.disable:
        with bar:
            yield bar
        return
    with _ticking(bar, every):
        yield bar


@contextmanager
def working(args, desc: str, *, every: float = 0.5):
    """An indeterminate bar (the step's name and the time it has taken, redrawn every
    ``every`` seconds) for a step the command cannot follow from outside, such as fitting
    a classifier; on a terminal and without ``--quiet``."""
    if _bars_off(args):
        yield
        return
    from tqdm import tqdm

    bar = tqdm(total=None, desc=desc, bar_format="{desc}: {elapsed}", file=sys.stderr, leave=False)
    with _ticking(bar, every):
        yield


class Printer:
    """Where a command prints: :meth:`step` for the account of the work (what was read, how
    long each step took, the files written), silent under ``--quiet``; :meth:`result` for
    what the command is run for (a report, an accuracy, a table), always printed."""

    def __init__(self, args, out):
        self.quiet = bool(getattr(args, "quiet", False))
        self.out = out

    def step(self, text: str) -> None:
        """Print ``text`` unless ``--quiet``."""
        if not self.quiet:
            print(text, file=self.out)

    def result(self, text: str) -> None:
        """Print ``text``."""
        print(text, file=self.out)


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
