"""Package-level checks: one version source, docstring examples, README/CI agreement."""

from __future__ import annotations

import doctest
import importlib
import pkgutil
import re
import sys
from pathlib import Path

import pytest

import geodesic_tda

ROOT = Path(__file__).resolve().parents[1]


def test_version_matches_pyproject():
    if sys.version_info < (3, 11):
        pytest.skip("tomllib needs Python 3.11")
    import tomllib

    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert geodesic_tda.__version__ == meta["project"]["version"]


def _modules():
    """Every public module of the package, subpackages' modules included."""
    names = ["geodesic_tda"]
    for info in pkgutil.walk_packages(geodesic_tda.__path__, "geodesic_tda."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return names


def test_the_doctests_cover_every_module():
    names = set(_modules())
    assert {"geodesic_tda.segmentation.estimator", "geodesic_tda.geometry.laplacian",
            "geodesic_tda.evaluate.protocols", "geodesic_tda.normalization"} <= names


@pytest.mark.parametrize("name", _modules())
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for test in finder.find(module, name, globs={}):
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} docstring example(s) failed in {name}"


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    block = re.search(r"## Run the tests\s+```(?:bash|sh)?\n(.+?)\n```", readme, re.S)
    assert block, "README needs a 'Run the tests' section with one command"
    command = block.group(1).strip()
    assert "\n" not in command, "the README test command must be one line"
    assert command in ci, ".ci/run must run the README's test command exactly"


def test_lazy_exports_resolve():
    for name in geodesic_tda.__all__:
        assert getattr(geodesic_tda, name) is not None, name
    assert geodesic_tda.VertexSegmenter is geodesic_tda.segmentation.VertexSegmenter
    with pytest.raises(AttributeError, match="has no attribute 'nope'"):
        geodesic_tda.nope  # noqa: B018
