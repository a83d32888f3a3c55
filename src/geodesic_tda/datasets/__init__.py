"""Labelled meshes (being split into modules: this commit only moves the file)."""

from .humanoid import *  # noqa: F403
from .humanoid import __all__, _build_skeleton, _field  # noqa: F401
