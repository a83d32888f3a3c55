"""The README's Python examples run as written (in a temporary folder, one namespace, in
order), so the front door stays true."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)


def test_readme_has_examples():
    blocks = python_blocks()
    assert len(blocks) >= 2
    assert any("VertexSegmenter" in b for b in blocks)


def test_readme_examples_run(tmp_path, monkeypatch):
    pytest.importorskip("geodesic_tda.persistence", reason="the engine is not built")
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for i, block in enumerate(python_blocks()):
        exec(compile(block, f"README.md python block {i + 1}", "exec"), namespace)
    # what the examples say they make
    assert namespace["d"].shape == (2, namespace["mesh"].n_vertices)
    assert namespace["q"].shape == (2, 21)
    assert not namespace["dgms"][0].flags.writeable
    assert (tmp_path / "human_dgms.npz").is_file() and (tmp_path / "humanoid.model").is_file()
    assert namespace["seg"].part_names_[:2] == ("head", "torso")
    assert namespace["labels"].shape == (namespace["human"].mesh.n_vertices,)
