"""Helpers of the command-line tests: run ``main([...])`` in-process, check a one-line
usage error, write a mesh as OFF by hand."""

from __future__ import annotations

from pathlib import Path

import geodesic_tda as gt
from geodesic_tda.cli import main

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
#: the options of the model of the ``trained_model`` fixture (small and seeded; one thread: bit-exact)
MODEL_OPTIONS = ("--train-size", "200", "--seed", "3", "--threads", "1")


def write_off(path: Path, mesh) -> Path:
    """Write a mesh as OFF by hand (file order kept)."""
    m = gt.as_mesh(mesh)
    lines = ["OFF", f"{m.n_vertices} {m.n_faces} 0"]
    lines += [" ".join(repr(float(x)) for x in v) for v in m.vertices]
    lines += ["3 " + " ".join(str(int(i)) for i in f) for f in m.faces]
    path.write_text("\n".join(lines) + "\n")
    return path


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_usage_error(capsys, argv, match):
    code, out, err = run(capsys, *argv)
    assert code == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err  # one line, no traceback
    assert "Traceback" not in err
    assert lines[0].startswith("geodesic-tda")
    assert ": error: " in lines[0]
    assert match in lines[0], lines[0]
    return lines[0]
