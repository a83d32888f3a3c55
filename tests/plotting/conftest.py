"""Fixtures of the plotting tests. Makes ``png_checks`` (next to this file) importable by name."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
import trimesh

# appended, not prepended: ``from conftest import ...`` must keep finding tests/conftest.py
_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.append(_HERE)

from geodesic_tda.datasets import make_humanoid  # noqa: E402


@pytest.fixture(scope="module")
def humanoid():
    return make_humanoid(n_vertices=1500, seed=3)


@pytest.fixture
def sphere():
    return trimesh.creation.icosphere(subdivisions=2)
