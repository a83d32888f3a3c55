"""The ``geodesic-tda`` command line.

Subcommands::

    geodesic-tda diagrams MESH [--basepoints 0,17,... | --n-basepoints K --seed S]
                          [--essential inf|drop|finite] [--min-persistence X]
                          [--threads N] -o OUT.npz
    geodesic-tda demo [--n-vertices 3000] [--out-dir DIR] [--seed S]
    geodesic-tda train --train A.off:A_labels.txt [--train ...] -o MODEL
    geodesic-tda segment (--train A.off:A_labels.txt [--train ...] | --model MODEL)
                         --predict B.off -o B_labels.txt [--vertex-labels B_vertices.txt]
                         [--png B.png] [--truth B_labels.txt]
                         [--sample N | --decimate N] [--transfer map|nearest|geodesic]
    geodesic-tda evaluate --root DIR --category Human [--protocol within|loo|across] [--ids 1-10]
    geodesic-tda mmd A.off B.off [--basepoints 100] [--permutations 1000]
    geodesic-tda stability MESH [--pairs 200] [--noise 0.05] [--png FIG.png]
    geodesic-tda --version

A mistake of the user (a missing file, a malformed option, a vertex index out
of range, a number too large) prints one line ``geodesic-tda <command>: error: ...``
on stderr and exits with status 2, without a traceback; every input is checked
before the work starts, so a failed check writes nothing. Progress bars (tqdm, on
stderr) are shown on every long step when stderr is a terminal: a counting bar where
the command can count (basepoints, meshes signed for training, the steps of a
prediction, experiments, pictures), the step's name and elapsed time where it cannot
(fitting the classifier, the protocols, ``--sample``/``--decimate``). ``-q`` prints
only the results.

One module per command (:mod:`.diagrams`, :mod:`.demo`, :mod:`.train`, :mod:`.segment`,
:mod:`.evaluate`, :mod:`.mmd`, :mod:`.stability`), each with ``add_parser`` and
``run``; :mod:`.common` holds the argument types, file checks, progress and clock,
:mod:`.segmenter` the options, training files, staged training and prediction and the
model files of the commands that use a segmenter. A new command is a new module added
to ``COMMANDS``.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence

from . import demo, diagrams, evaluate, mmd, segment, stability, train
from .common import PROG, Parser, UsageError, one_line

__all__ = ["main", "build_parser", "UsageError"]

# the command modules, in the order of the help
COMMANDS = (diagrams, demo, train, segment, evaluate, mmd, stability)


def _version() -> str:
    from .. import __version__

    return __version__


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``geodesic-tda`` (for documentation and tests)."""
    parser = Parser(
        prog=PROG,
        description="Geodesic H0 persistence diagrams of mesh vertices, and what to do with them.",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)

    common = Parser(add_help=False)
    common.add_argument("-q", "--quiet", action="store_true",
                        help="no progress bars and no account of the work: print only the results "
                             "(the report, the table, the accuracy); errors and warnings still go to stderr")
    for command in COMMANDS:
        command.add_parser(sub, common)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 2 usage or input error).

    Examples
    --------
    >>> from geodesic_tda.cli import main
    >>> main(["--version"])  # doctest: +ELLIPSIS
    geodesic-tda ...
    0
    """
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    where = PROG
    out = sys.stdout
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help(out)
            return 2
        where = f"{PROG} {args.command}"

        def show(message, category, filename, lineno, file=None, line=None):
            print(f"{where}: warning: {' '.join(str(message).split())}", file=sys.stderr)

        with warnings.catch_warnings():
            # the library's warnings (UserWarning, e.g. a mesh with several components)
            # are shown once each, as one line
            warnings.simplefilter("default", UserWarning)
            warnings.showwarning = show
            return int(args.run(args, out))
    except SystemExit as exc:  # --help, --version
        return int(exc.code or 0) if not isinstance(exc.code, str) else 2
    except UsageError as exc:
        if where == PROG and argv:
            command = next((a for a in argv if not a.startswith("-")), None)
            if command in sub_commands():
                where = f"{PROG} {command}"
        print(f"{where}: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except (ValueError, TypeError, IndexError, OSError, OverflowError) as exc:  # the library's input errors
        print(f"{where}: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except MemoryError as exc:  # e.g. an option asking for arrays larger than the machine
        print(f"{where}: error: out of memory{': ' + one_line(exc) if str(exc) else ''} "
              "(ask for fewer basepoints, pairs or permutations)", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{where}: interrupted", file=sys.stderr)
        return 130


def sub_commands() -> tuple[str, ...]:
    """The names of the commands (``diagrams``, ``demo``, ...)."""
    return tuple(c.__name__.rsplit(".", 1)[-1] for c in COMMANDS)
