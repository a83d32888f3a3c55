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


_FLOAT = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


class FloatTolerantChecker(doctest.OutputChecker):
    """The doctest checker, except that a number printed with a decimal point or an exponent
    may differ from the one written by a rounding error (relative 1e-9, absolute 1e-12),
    everything else in the output exactly: a docstring that prints the ``1.0`` its
    floating-point pipeline gives on one machine reads ``0.9999999999999999`` on another
    (``branch_layout``'s median under OpenBLAS's Sandy Bridge kernels)."""

    def check_output(self, want, got, optionflags):
        if super().check_output(want, got, optionflags):
            return True
        w, g = _FLOAT.findall(want), _FLOAT.findall(got)
        if len(w) != len(g) or not super().check_output(_FLOAT.sub("0", want), _FLOAT.sub("0", got), optionflags):
            return False
        for a, b in zip(w, g):
            if a == b:
                continue
            if not any(c in a + b for c in ".eE"):  # integers: exactly
                return False
            x, y = float(a), float(b)
            if abs(x - y) > max(1e-12, 1e-9 * max(abs(x), abs(y))):
                return False
        return True


def test_float_tolerant_checker():
    check = FloatTolerantChecker().check_output
    flags = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
    assert check("1.0\n", "0.9999999999999999\n", flags)
    assert check("(5, array([0.25, 1.5]))\n", "(5, array([0.25000000000000006, 1.5]))\n", flags)
    assert not check("1.0\n", "1.0001\n", flags)  # not a rounding error
    assert not check("(5, 1.0)\n", "(6, 1.0)\n", flags)  # integers exactly
    assert not check("1.0 m\n", "1.0 s\n", flags)  # the words exactly
    assert not check("1.0\n", "1.0 2.0\n", flags)
    assert check("x = 1...\n", "x = 1.25 and more\n", flags)  # the flags still apply


@pytest.mark.parametrize("name", _modules())
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(checker=FloatTolerantChecker(),
                                   optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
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
