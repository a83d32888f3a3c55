"""Vectorizations of persistence diagrams (being split into modules: this commit only moves
the file)."""

from .landscapes import *  # noqa: F403
from .landscapes import __all__, _KERNELS, _n_threads  # noqa: F401
