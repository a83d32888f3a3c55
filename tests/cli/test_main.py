"""The command line as a whole: no command, help, version, the installed script and
``python -m geodesic_tda.cli``."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest
from cli_helpers import assert_usage_error, run

import geodesic_tda as gt


def test_no_command_and_unknown_command(capsys, octa_off, tmp_path):
    code, out, _ = run(capsys)
    assert code == 2 and "diagrams" in out and "demo" in out
    assert_usage_error(capsys, ["frobnicate"], "invalid choice: 'frobnicate'")
    assert_usage_error(capsys, ["diagrams", octa_off, "-o", tmp_path / "x.npz", "--bogus"],
                       "unrecognized arguments: --bogus")


def test_help_exits_zero(capsys):
    code, out, _ = run(capsys, "diagrams", "--help")
    assert code == 0 and "--n-basepoints" in out


def test_version(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0
    assert out.strip() == f"geodesic-tda {gt.__version__}"


def test_installed_console_script():
    exe = shutil.which("geodesic-tda")
    if exe is None:
        pytest.skip("the geodesic-tda console script is not on PATH (package not installed)")
    res = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == f"geodesic-tda {gt.__version__}"
    res = subprocess.run([exe, "diagrams", "no_such_file.off", "-o", "x.npz"], capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 2
    assert res.stderr.strip() == "geodesic-tda diagrams: error: mesh file not found: 'no_such_file.off'"


def test_module_entry_point():
    res = subprocess.run([sys.executable, "-m", "geodesic_tda.cli", "--version"], capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().startswith("geodesic-tda ")
