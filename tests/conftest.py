"""Shared fixtures: tiny meshes whose diagrams can be checked by hand, the
Labeled PSB sample meshes (skipped when absent), and hypothesis profiles.

Hypothesis profiles: ``default`` keeps the whole suite fast (25 examples per
property); ``thorough`` (``HYPOTHESIS_PROFILE=thorough pytest``) runs 500.
"""

from __future__ import annotations

import os
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

# pytest runs with --import-mode=importlib, which puts nothing on sys.path: make
# the helper modules next to this file (strategies.py, reference.py) importable.
_HERE = Path(__file__).resolve().parent
if str(_HERE) not in sys.path:
    sys.path.insert(0, str(_HERE))

import geodesic_tda as gt  # noqa: E402

# When a hypothesis test fails, its pytest plugin imports libcst to suggest a patch;
# in this environment that import emits a DeprecationWarning (mypy_extensions), which
# filterwarnings=error turns into an INTERNALERROR hiding the real failure. Import it
# once here with warnings silenced so the later import is a no-op.
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    try:
        import hypothesis.extra._patching  # noqa: F401
    except Exception:  # libcst missing or broken: the plugin then skips the patch
        pass

settings.register_profile(
    "default",
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.register_profile(
    "thorough",
    max_examples=500,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

PSB_ROOT = Path(__file__).resolve().parents[2] / "shared" / "data" / "labeled_psb"
if not PSB_ROOT.is_dir():
    PSB_ROOT = Path("/work/shared/data/labeled_psb")


# -- tiny meshes -----------------------------------------------------------------------
@pytest.fixture
def triangle() -> gt.Mesh:
    """One equilateral triangle with unit edges."""
    h = np.sqrt(3.0) / 2.0
    return gt.Mesh([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, h, 0.0]], [[0, 1, 2]])


def _tetrahedron_vertices() -> np.ndarray:
    # regular, edge length 2*sqrt(2)
    return np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=np.float64)


_TET_FACES = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]], dtype=np.int64)


@pytest.fixture
def tetrahedron() -> gt.Mesh:
    """A regular tetrahedron (edge length 2*sqrt(2))."""
    return gt.Mesh(_tetrahedron_vertices(), _TET_FACES)


@pytest.fixture
def octahedron() -> gt.Mesh:
    """The regular octahedron with vertices at +-e_i (edge length sqrt(2))."""
    v = np.array(
        [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64
    )
    f = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]]
    return gt.Mesh(v, f)


@pytest.fixture
def two_tetrahedra() -> gt.Mesh:
    """Two disjoint regular tetrahedra (vertices 0-3 and 4-7): two components."""
    v = np.vstack([_tetrahedron_vertices(), _tetrahedron_vertices() + [10.0, 0.0, 0.0]])
    return gt.Mesh(v, np.vstack([_TET_FACES, _TET_FACES + 4]))


@pytest.fixture
def degenerate_mesh() -> gt.Mesh:
    """The tetrahedron plus faces with repeated vertices ([0, 0, 1], [2, 2, 2]) and a
    duplicated face: same edge graph as the tetrahedron (6 edges)."""
    faces = np.vstack([_TET_FACES, [[0, 0, 1], [2, 2, 2], [2, 1, 0]]])
    return gt.Mesh(_tetrahedron_vertices(), faces)


@pytest.fixture
def bowtie() -> gt.Mesh:
    """Two triangles sharing vertex 0; seen from vertex 0, the left wing (at
    distance 1) is a local maximum of distance, the right wing (distance 2) the
    global one. Diagram of basepoint 0: {(-2, inf), (-1, 0)}."""
    v = [[0, 0, 0], [-0.6, 0.8, 0], [-0.6, -0.8, 0], [1.2, 1.6, 0], [1.2, -1.6, 0]]
    return gt.Mesh(v, [[0, 1, 2], [0, 3, 4]])


@pytest.fixture
def icosphere():
    """A trimesh icosphere (162 vertices), as a ``trimesh.Trimesh``."""
    import trimesh

    return trimesh.creation.icosphere(subdivisions=2)


# -- sample meshes ---------------------------------------------------------------------
def psb_mesh_path(category: str, mesh_id: int) -> Path:
    """Path of a Labeled PSB mesh, or ``pytest.skip`` when the data is absent."""
    for name in (f"{mesh_id}.off.gz", f"{mesh_id}.off"):
        p = PSB_ROOT / category / name
        if p.is_file():
            return p
    pytest.skip(f"Labeled PSB sample mesh {category}/{mesh_id} not found under {PSB_ROOT}")


@pytest.fixture(params=[("Hand", 185), ("Human", 9)], ids=lambda p: f"{p[0]}{p[1]}")
def psb_mesh(request) -> gt.Mesh:
    """A couple of Labeled PSB meshes (skipped with a message when the data is absent)."""
    return gt.load_mesh(psb_mesh_path(*request.param))


@pytest.fixture(scope="session")
def humans():
    """Three procedural humanoids of about 1500 vertices (seed 5), shared by the tests of
    the segmenter and its stages; do not modify them."""
    from geodesic_tda.datasets import make_humanoid_dataset

    return make_humanoid_dataset(3, n_vertices=1500, seed=5)


def fast_segmenter(**kw):
    """A VertexSegmenter that fits in a second: 60 trees, 400 training vertices per mesh,
    seeded, one thread (other parameters as given or the defaults)."""
    from sklearn.ensemble import ExtraTreesClassifier

    kw.setdefault("classifier", ExtraTreesClassifier(60, random_state=0))
    kw.setdefault("train_size", 400)
    kw.setdefault("random_state", 0)
    kw.setdefault("n_jobs", 1)
    return gt.segmentation.VertexSegmenter(**kw)
