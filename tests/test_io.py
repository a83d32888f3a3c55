"""atomic_write: what each kind of output path becomes (a new or regular file is replaced
atomically, a link is followed, a special file is written through, a directory refused),
errors naming the path given, and the temporaries on errors and signals."""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import textwrap
import threading

import pytest

from geodesic_tda._io import atomic_write


def _leftovers(directory):
    return sorted(p.name for p in directory.iterdir() if p.name.endswith(".tmp"))


def _write(data: bytes):
    return lambda fh: fh.write(data)


# -- regular files and new paths: replaced atomically ---------------------------------------
def test_new_file(tmp_path):
    p = atomic_write(tmp_path / "a.bin", _write(b"new"))
    assert p == tmp_path / "a.bin" and p.read_bytes() == b"new"
    assert _leftovers(tmp_path) == []


def test_new_file_relative_to_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert atomic_write("b.bin", _write(b"x")).read_bytes() == b"x"


def test_regular_file_is_replaced_and_keeps_its_mode(tmp_path):
    p = tmp_path / "a.bin"
    p.write_bytes(b"old content")
    os.chmod(p, 0o640)
    atomic_write(p, _write(b"new"))
    assert p.read_bytes() == b"new"
    assert stat.S_IMODE(os.stat(p).st_mode) == 0o640


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write any file")
def test_read_only_file_is_refused(tmp_path):
    p = tmp_path / "a.bin"
    p.write_bytes(b"keep me")
    os.chmod(p, 0o444)
    with pytest.raises(PermissionError, match=r"cannot write '.*a.bin': the file is not writable"):
        atomic_write(p, _write(b"new"))
    assert p.read_bytes() == b"keep me" and _leftovers(tmp_path) == []


def test_failed_write_keeps_the_old_file(tmp_path):
    p = tmp_path / "a.bin"
    p.write_bytes(b"old")

    def fail(fh):
        fh.write(b"half")
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        atomic_write(p, fail)
    assert p.read_bytes() == b"old" and _leftovers(tmp_path) == []


def test_write_error_names_the_path_not_the_temporary(tmp_path):
    def disk_full(fh):
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError, match=r"^\[Errno 28\] cannot write '.*out.npz': No space left on device$") as info:
        atomic_write(tmp_path / "out.npz", disk_full)
    assert ".tmp" not in str(info.value) and _leftovers(tmp_path) == []


def test_unwritable_place_names_the_path():
    """-o /proc/x.npz reported the temporary's name."""
    with pytest.raises(OSError, match=r"cannot write '/proc/x.npz': ") as info:
        atomic_write("/proc/x.npz", _write(b"x"))
    assert ".tmp" not in str(info.value)


def test_missing_directory(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"cannot write '.*nodir/a.bin': directory '.*nodir' does not exist"):
        atomic_write(tmp_path / "nodir" / "a.bin", _write(b"x"))
    assert not (tmp_path / "nodir").exists()


def test_directory_is_refused(tmp_path):
    (tmp_path / "d").mkdir()
    with pytest.raises(IsADirectoryError, match=r"cannot write '.*d': it is a directory"):
        atomic_write(tmp_path / "d", _write(b"x"))
    assert (tmp_path / "d").is_dir() and _leftovers(tmp_path) == []


def test_path_through_a_file_is_refused(tmp_path):
    (tmp_path / "f").write_bytes(b"")
    with pytest.raises(NotADirectoryError, match=r"cannot write '.*f/a.bin': Not a directory"):
        atomic_write(tmp_path / "f" / "a.bin", _write(b"x"))


# -- symbolic links: followed to their target ------------------------------------------------
def test_symlink_is_followed(tmp_path):
    """The link was replaced by a file and its target left untouched."""
    (tmp_path / "sub").mkdir()
    target = tmp_path / "sub" / "real.bin"
    target.write_bytes(b"old")
    os.chmod(target, 0o600)
    link = tmp_path / "link.bin"
    link.symlink_to(os.path.join("sub", "real.bin"))  # relative to the link's directory
    atomic_write(link, _write(b"new"))
    assert link.is_symlink() and os.readlink(link) == os.path.join("sub", "real.bin")
    assert target.read_bytes() == b"new" and stat.S_IMODE(os.stat(target).st_mode) == 0o600
    assert _leftovers(tmp_path) == [] and _leftovers(tmp_path / "sub") == []


def test_chain_of_symlinks(tmp_path):
    real = tmp_path / "real.bin"
    real.write_bytes(b"old")
    (tmp_path / "one").symlink_to(real)
    (tmp_path / "two").symlink_to("one")
    atomic_write(tmp_path / "two", _write(b"new"))
    assert real.read_bytes() == b"new" and (tmp_path / "two").is_symlink() and (tmp_path / "one").is_symlink()


def test_dangling_symlink_creates_its_target(tmp_path):
    link = tmp_path / "link.bin"
    link.symlink_to("made.bin")
    atomic_write(link, _write(b"x"))
    assert link.is_symlink() and (tmp_path / "made.bin").read_bytes() == b"x"


def test_dangling_symlink_into_a_missing_directory(tmp_path):
    link = tmp_path / "link.bin"
    link.symlink_to(tmp_path / "gone" / "x.bin")
    with pytest.raises(FileNotFoundError, match=r"cannot write '.*link.bin' \(the link's target '.*gone/x.bin'\)"):
        atomic_write(link, _write(b"x"))
    assert link.is_symlink()


def test_symlink_loop(tmp_path):
    (tmp_path / "a").symlink_to("b")
    (tmp_path / "b").symlink_to("a")
    with pytest.raises(OSError, match=r"cannot write '.*a': Too many levels of symbolic links"):
        atomic_write(tmp_path / "a", _write(b"x"))
    assert (tmp_path / "a").is_symlink() and (tmp_path / "b").is_symlink()


def test_symlink_to_a_directory_is_refused(tmp_path):
    (tmp_path / "d").mkdir()
    (tmp_path / "link").symlink_to("d")
    with pytest.raises(IsADirectoryError, match="it is a directory"):
        atomic_write(tmp_path / "link", _write(b"x"))
    assert (tmp_path / "link").is_symlink()


# -- special files: written through ------------------------------------------------------------
def _read_fifo(path, out):
    with open(path, "rb") as fh:
        out.append(fh.read())


def _fifo_reader(fifo, got):
    """A thread reading ``fifo`` to its end (a daemon: a regression must not hang the run)."""
    reader = threading.Thread(target=_read_fifo, args=(fifo, got), daemon=True)
    reader.start()
    return reader


def _finish_reader(reader, fifo):
    """Wait for the reader; if it still waits for a writer (the write went elsewhere), give it
    an empty one. Opening without blocking: a plain open for writing waits forever once the
    reader is gone (it hung the run when the reader finished just after an is_alive check)."""
    reader.join(10)
    if reader.is_alive():
        try:
            os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
        except OSError:  # no reader any more
            pass
        reader.join(10)


def test_fifo_is_written_through(tmp_path):
    """A FIFO was replaced by a regular file (and its reader never saw the data)."""
    fifo = tmp_path / "f"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = _fifo_reader(fifo, got)
    try:
        atomic_write(fifo, _write(b"through the pipe" * 1000))
    finally:
        _finish_reader(reader, fifo)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert got == [b"through the pipe" * 1000]
    assert _leftovers(tmp_path) == []


def test_symlink_to_a_fifo(tmp_path):
    fifo = tmp_path / "f"
    os.mkfifo(fifo)
    (tmp_path / "link").symlink_to("f")
    got: list[bytes] = []
    reader = _fifo_reader(fifo, got)
    try:
        atomic_write(tmp_path / "link", _write(b"abc"))
    finally:
        _finish_reader(reader, fifo)
    assert got == [b"abc"] and (tmp_path / "link").is_symlink() and stat.S_ISFIFO(os.lstat(fifo).st_mode)


@pytest.mark.skipif(os.geteuid() == 0, reason="a regression would replace the machine's /dev/null as root")
def test_dev_null_is_written_through():
    before = os.stat("/dev/null")
    atomic_write("/dev/null", _write(b"discarded"))
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and (after.st_ino, after.st_rdev) == (before.st_ino, before.st_rdev)


@pytest.mark.skipif(os.geteuid() != 0, reason="making a device node needs root")
def test_device_node_is_not_replaced(tmp_path):
    """As root, -o /dev/null replaced the device node with a regular file (tested on a
    copy of the node, so that a regression cannot break the machine's /dev/null)."""
    node = tmp_path / "null"
    os.mknod(node, 0o666 | stat.S_IFCHR, os.stat("/dev/null").st_rdev)
    atomic_write(node, _write(b"discarded"))
    assert stat.S_ISCHR(os.lstat(node).st_mode) and _leftovers(tmp_path) == []


def test_write_through_writer_that_seeks(tmp_path):
    """The writer gets a real (seekable) file even when the output is a pipe."""
    fifo = tmp_path / "f"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = _fifo_reader(fifo, got)

    def seeking(fh):
        fh.write(b"xxxx-tail")
        fh.seek(0)
        fh.write(b"head")

    try:
        atomic_write(fifo, seeking)
    finally:
        _finish_reader(reader, fifo)
    assert got == [b"head-tail"]


def test_write_through_error_names_the_path(tmp_path):
    fifo = tmp_path / "f"
    os.mkfifo(fifo)

    def fail(fh):
        raise OSError(5, "Input/output error")

    with pytest.raises(OSError, match=r"cannot write '.*f': Input/output error"):
        atomic_write(fifo, fail)  # fails before the FIFO is opened: no reader needed
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


# -- signals ------------------------------------------------------------------------------------
_CHILD = textwrap.dedent(
    """
    import os, signal, sys, threading, time
    from geodesic_tda._io import atomic_write
    path, mode = sys.argv[1], sys.argv[2]
    # the default dispositions, whatever the test run inherited (under nohup SIGHUP is ignored,
    # and an ignored signal is left ignored)
    for s in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, signal.SIG_DFL)

    def slow(fh):
        fh.write(b"partial")
        fh.flush()
        print("writing", flush=True)
        time.sleep(30)

    if mode == "handler":  # the program's own handler, which exits
        signal.signal(signal.SIGTERM, lambda s, f: sys.exit(7))
    if mode == "thread":  # the write in another thread, the main thread idle
        t = threading.Thread(target=atomic_write, args=(path, slow), daemon=True)
        t.start()
        t.join()
    else:
        atomic_write(path, slow)
    """
)


def _interrupt(tmp_path, signum, mode="main"):
    out = tmp_path / "out.npz"
    child = subprocess.Popen([sys.executable, "-c", _CHILD, str(out), mode], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline() == "writing\n"
        assert len(_leftovers(tmp_path)) == 1  # the temporary exists while the write runs
        child.send_signal(signum)
        code = child.wait(30)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
        child.stdout.close()
    return code, out


@pytest.mark.parametrize("name", ["SIGTERM", "SIGHUP"])
def test_signal_removes_the_temporary(tmp_path, name):
    """A SIGTERM during a write left a hidden .NAME.*.tmp beside the target."""
    signum = getattr(signal, name)
    code, out = _interrupt(tmp_path, signum)
    assert code == -signum  # the default action still ends the process, by that signal
    assert _leftovers(tmp_path) == [] and not out.exists()


def test_sigterm_with_the_programs_own_handler(tmp_path):
    code, out = _interrupt(tmp_path, signal.SIGTERM, "handler")
    assert code == 7  # its handler ran (and exited)
    assert _leftovers(tmp_path) == [] and not out.exists()


def test_sigkill_leaves_the_documented_temporary(tmp_path):
    """No handler runs on SIGKILL: the leftover is the documented .NAME.*.tmp."""
    code, out = _interrupt(tmp_path, signal.SIGKILL)
    assert code == -signal.SIGKILL
    (left,) = _leftovers(tmp_path)
    assert left.startswith(".out.npz.") and not out.exists()


def test_sigterm_while_only_another_thread_writes(tmp_path):
    """Handlers install from the main thread only: a write in another thread, with the
    main thread idle, leaves its temporary like a SIGKILL (documented)."""
    code, out = _interrupt(tmp_path, signal.SIGTERM, "thread")
    assert code == -signal.SIGTERM
    assert len(_leftovers(tmp_path)) == 1 and not out.exists()


@pytest.fixture
def default_signals():
    """SIGTERM and SIGHUP at their default action for the test (a run under nohup inherits
    SIGHUP ignored), restored afterwards."""
    saved = {s: signal.signal(s, signal.SIG_DFL) for s in (signal.SIGTERM, signal.SIGHUP)}
    yield
    for s, handler in saved.items():
        signal.signal(s, handler)


def test_handlers_are_restored(tmp_path, default_signals):
    before = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGHUP)}
    seen = {}

    def look(fh):
        seen.update({s: signal.getsignal(s) for s in before})
        fh.write(b"x")

    atomic_write(tmp_path / "a", look)
    assert all(seen[s] is not before[s] for s in before)  # ours, during the write
    assert {s: signal.getsignal(s) for s in before} == before


def test_an_ignored_signal_stays_ignored(tmp_path, default_signals):
    """A program that ignores SIGHUP (as under nohup) keeps ignoring it during a write."""
    signal.signal(signal.SIGHUP, signal.SIG_IGN)
    seen = {}

    def look(fh):
        seen.update({s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGHUP)})
        fh.write(b"x")

    atomic_write(tmp_path / "a", look)
    assert seen[signal.SIGHUP] == signal.SIG_IGN and seen[signal.SIGTERM] != signal.SIG_DFL
    assert signal.getsignal(signal.SIGHUP) == signal.SIG_IGN
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL


def test_write_from_another_thread(tmp_path):
    errors = []

    def run():
        try:
            atomic_write(tmp_path / "t.bin", _write(b"from a thread"))
        except BaseException as exc:  # pragma: no cover - reported below
            errors.append(exc)

    t = threading.Thread(target=run)
    t.start()
    t.join()
    assert errors == [] and (tmp_path / "t.bin").read_bytes() == b"from a thread"
