"""The datasets package: every public name re-exported, each module loaded only when used."""

from __future__ import annotations

import subprocess
import sys

import pytest

from geodesic_tda import datasets
from geodesic_tda.datasets import humanoid, labels, psb


def test_every_public_name_resolves_to_its_module():
    homes = {"labels": labels, "psb": psb, "humanoid": humanoid}
    for name in datasets.__all__:
        owner = [m for m in homes.values() if name in m.__all__]
        assert len(owner) == 1, name
        assert getattr(datasets, name) is getattr(owner[0], name)
    assert set(datasets.__all__) <= set(dir(datasets))
    with pytest.raises(AttributeError, match="geodesic_tda.datasets' has no attribute 'nope'"):
        datasets.nope  # noqa: B018


def _loaded_after(statement: str) -> set[str]:
    code = (f"import sys\n{statement}\n"
            "print(' '.join(m for m in sys.modules if m.startswith('geodesic_tda.datasets.')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(out.stdout.split())


def test_labels_load_neither_the_humanoid_nor_the_psb_reader():
    # segmentation imports LabeledMesh: that must not pull in the ~500-line generator
    assert _loaded_after("from geodesic_tda.datasets.labels import LabeledMesh") == {"geodesic_tda.datasets.labels"}
    assert _loaded_after("from geodesic_tda.datasets import LabeledMesh") == {"geodesic_tda.datasets.labels"}
    assert _loaded_after("from geodesic_tda.datasets import read_face_labels") == {
        "geodesic_tda.datasets.labels", "geodesic_tda.datasets.psb"}
    assert "geodesic_tda.datasets.humanoid" in _loaded_after("import geodesic_tda as gt; gt.datasets.make_humanoid")
