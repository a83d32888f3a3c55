"""The command line's shared parts: the argument types (counts and fractions, index lists kept
unexpanded, bounded counts), the folder check, the progress bars and ``--quiet``."""

from __future__ import annotations

import argparse
import io
from types import SimpleNamespace

import numpy as np
import pytest

from geodesic_tda.cli import common


@pytest.mark.parametrize(
    "text, expected",
    [("1", 1), ("500", 500), ("+7", 7), ("99999999999999999999999", 99999999999999999999999),
     ("1.0", 1.0), ("0.5", 0.5), ("1e-1", 0.1), (".25", 0.25)],
)
def test_vertex_budget_integer_is_a_count_and_point_is_a_fraction(text, expected):
    got = common.vertex_budget(text)
    assert got == expected and type(got) is type(expected)  # "1.0" is the fraction 1.0, "1" one vertex


@pytest.mark.parametrize("text", ["0", "-1", "0.0", "1.5", "1000.0", "1e3", "inf", "nan", "x", ""])
def test_vertex_budget_errors(text):
    with pytest.raises(argparse.ArgumentTypeError, match=r"must be a vertex count >= 1 \(an integer such as 500\) "
                                                         r"or a fraction in \(0, 1\]"):
        common.vertex_budget(text)


def test_index_list_is_checked_before_it_is_expanded():
    big = common.basepoint_list("0-50000000")
    assert big.ranges == ((0, 50_000_000),) and big.count == 50_000_001
    assert big.first_at_least(6) == 6  # the first out-of-range vertex, found without expanding
    huge = common.basepoint_list("3,99999999999999999999999")
    assert huge.first_at_least(10) == 99999999999999999999999
    assert huge.first_at_least(10**30) is None
    some = common.basepoint_list("3, 0-4,700")
    assert some.first_at_least(701) is None
    np.testing.assert_array_equal(some.indices(), [3, 0, 1, 2, 3, 4, 700])
    assert some.indices().dtype == np.int64
    assert some.first_at_least(700) == 700 and some.first_at_least(4) == 4


def test_id_list_refuses_absurd_ranges():
    assert common.id_list("1-3,8") == [1, 2, 3, 8]
    with pytest.raises(argparse.ArgumentTypeError, match="'1-50000000' names 50000000 meshes, more than 100000"):
        common.id_list("1-50000000")
    with pytest.raises(argparse.ArgumentTypeError, match="must be comma-separated mesh ids"):
        common.id_list("a-b")


@pytest.mark.parametrize("text", ["0", "-2", "1025", "1099511627776", "2.5", "all"])
def test_threads_bounds(text):
    with pytest.raises(argparse.ArgumentTypeError, match=r"must be an integer from 1 to 1024 \(or -1 for all cores\)"):
        common.threads(text)


def test_threads_and_bounded_ints():
    assert common.threads("-1") == -1 and common.threads("1024") == 1024
    parse = common.int_at_least(1, 10)
    assert parse("10") == 10
    with pytest.raises(argparse.ArgumentTypeError, match="must be an integer from 1 to 10, got '11'"):
        parse("11")
    with pytest.raises(argparse.ArgumentTypeError, match="must be an integer >= 0, got '-1'"):
        common.nonnegative_int("-1")


def test_output_dir_checks_without_creating(tmp_path):
    assert common.output_dir(str(tmp_path), "--out-dir") == tmp_path
    new = tmp_path / "x" / "y"
    assert common.output_dir(str(new), "--out-dir") == new
    assert not (tmp_path / "x").exists()
    (tmp_path / "f").write_text("")
    with pytest.raises(common.UsageError, match="--out-dir '.*f' exists and is not a directory"):
        common.output_dir(str(tmp_path / "f"), "--out-dir")
    with pytest.raises(common.UsageError, match="cannot make --out-dir '.*sub': '.*f' is not a writable directory"):
        common.output_dir(str(tmp_path / "f" / "sub"), "--out-dir")


def test_figure_path_checks_the_format(tmp_path):
    assert common.figure_path(str(tmp_path / "a.svg"), "--png file").name == "a.svg"
    with pytest.raises(common.UsageError, match="--png file: cannot write .* unknown image format 'xyz'"):
        common.figure_path(str(tmp_path / "a.xyz"), "--png file")


def test_bars_only_on_a_terminal_and_never_quiet(monkeypatch, capsys):
    loud, quiet = SimpleNamespace(quiet=False), SimpleNamespace(quiet=True)
    monkeypatch.setattr(common, "is_terminal", lambda: False)
    with common.progress(loud, total=2, desc="counting") as bar:
        bar.update(2)
    with common.working(loud, "thinking"):
        pass
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(common, "is_terminal", lambda: True)
    with common.progress(loud, total=2, desc="counting") as bar:
        bar.update(2)
    with common.working(loud, "thinking", every=0.01):
        import time

        time.sleep(0.05)  # a few redraws from the ticking thread
    err = capsys.readouterr().err
    assert "counting" in err and "thinking" in err
    with common.progress(quiet, total=2, desc="counting") as bar:
        bar.update(2)
    with common.working(quiet, "thinking"):
        pass
    assert capsys.readouterr().err == ""


def test_working_stops_its_thread_on_error(monkeypatch):
    import threading

    monkeypatch.setattr(common, "is_terminal", lambda: True)
    before = threading.active_count()
    with pytest.raises(RuntimeError, match="boom"):
        with common.working(SimpleNamespace(quiet=False), "failing", every=0.01):
            raise RuntimeError("boom")
    assert threading.active_count() == before


def test_printer_quiet_keeps_results_only():
    out = io.StringIO()
    say = common.Printer(SimpleNamespace(quiet=True), out)
    say.step("read 3 meshes")
    say.result("accuracy 90%")
    assert out.getvalue() == "accuracy 90%\n"
    out = io.StringIO()
    say = common.Printer(SimpleNamespace(quiet=False), out)
    say.step("read 3 meshes")
    say.result("accuracy 90%")
    assert out.getvalue() == "read 3 meshes\naccuracy 90%\n"
