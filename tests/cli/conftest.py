"""Fixtures of the command-line tests: small meshes written as files, labelled humanoids in
the Labeled PSB layout. Makes ``cli_helpers`` (next to this file) importable by name."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

# appended, not prepended: ``from conftest import ...`` must keep finding tests/conftest.py
_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.append(_HERE)

from cli_helpers import MODEL_OPTIONS, write_off  # noqa: E402

import geodesic_tda as gt  # noqa: E402
from geodesic_tda.datasets import make_humanoid  # noqa: E402


@pytest.fixture
def octa_off(tmp_path):
    v = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
    f = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]]
    return write_off(tmp_path / "octa.off", gt.Mesh(np.array(v, float) * [1.0, 1.3, 0.7], f))


@pytest.fixture(scope="module")
def humanoid():
    return make_humanoid(n_vertices=1200, seed=2)


@pytest.fixture
def humanoid_off(tmp_path, humanoid):
    return write_off(tmp_path / "human.off", humanoid)


@pytest.fixture
def spheres(tmp_path):
    a = write_off(tmp_path / "a.off", trimesh.creation.icosphere(subdivisions=2))
    b = write_off(tmp_path / "b.off", trimesh.creation.icosphere(subdivisions=2, radius=1.0))
    return a, b


@pytest.fixture(scope="module")
def labelled_humanoids(tmp_path_factory):
    from geodesic_tda.datasets import make_humanoid_dataset, write_face_labels

    root = tmp_path_factory.mktemp("humanoids")
    meshes = make_humanoid_dataset(3, n_vertices=1000, seed=4)
    for m in meshes:
        write_off(root / f"{m.id}.off", m)
        write_face_labels(root / f"{m.id}_labels.txt", m.face_labels, m.part_names)
    return root, meshes


@pytest.fixture(scope="module")
def psb_root(labelled_humanoids, tmp_path_factory):
    """A Labeled PSB layout (root/Toy/<id>.off + <id>_labels.txt) of three small humanoids."""
    src, meshes = labelled_humanoids
    root = tmp_path_factory.mktemp("psb")
    (root / "Toy").mkdir()
    for m in meshes:
        for name in (f"{m.id}.off", f"{m.id}_labels.txt"):
            shutil.copy(src / name, root / "Toy" / name)
    return root


@pytest.fixture
def terminal(monkeypatch):
    """Make the command line believe stderr is a terminal, so it draws its progress bars."""
    from geodesic_tda.cli import common

    monkeypatch.setattr(common, "is_terminal", lambda: True)


@pytest.fixture
def no_training(monkeypatch):
    """Training or signing a mesh fails the test: every check must come before them."""
    from geodesic_tda.segmentation import VertexSegmenter

    def refuse(self, *args, **kwargs):
        raise AssertionError("the work started before every input was checked")

    for name in ("fit", "fit_prepared", "prepare"):
        monkeypatch.setattr(VertexSegmenter, name, refuse)


@pytest.fixture(scope="module")
def trained_model(labelled_humanoids, tmp_path_factory):
    """A model file written by ``geodesic-tda train`` on humanoids 0 and 1 (``MODEL_OPTIONS``)."""
    from geodesic_tda.cli import main

    root, _ = labelled_humanoids
    path = tmp_path_factory.mktemp("model") / "humanoid.model"
    code = main(["train", "--train", str(root / "0.off"), "--train", str(root / "1.off"), *MODEL_OPTIONS,
                 "-o", str(path), "-q"])
    assert code == 0
    return path
