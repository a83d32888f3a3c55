"""Files the library writes: atomically (a temporary file beside the target, then a rename).

The ground floor, with :mod:`._validation`: imported by every layer that writes a file.
"""

from __future__ import annotations

import errno
import os
import shutil
import signal
import stat
import tempfile
import threading
from contextlib import contextmanager
from pathlib import Path

__all__ = ["atomic_write"]


def _umask() -> int:
    """The process umask, read without changing it where the OS allows."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except OSError:
        pass
    mask = os.umask(0o022)  # elsewhere: set and restore (briefly process-wide)
    os.umask(mask)
    return mask


def atomic_write(path: str | os.PathLike, write, suffix: str = "") -> Path:
    """Write a file: ``write(fileobj)`` fills a binary file object, whose content then
    appears at ``path`` all at once.

    What ``path`` is decides how:

    * a new path or a regular file: the content goes to a temporary file beside the
      target, ``.NAME.XXXXXXXX<suffix>.tmp``, which is then renamed over it, so that
      ``path`` holds either its old content or the whole new one, never a part. A
      replaced file keeps its permission bits (a new one gets the umask's), not its
      other hard links (they keep the old content); one that is not writable is refused
      (``PermissionError``), as ``open(path, "w")`` would.
    * a symbolic link: followed (as by the shell's ``>``) to its final target, which
      is written as above; the link stays a link. A dangling link creates its target.
    * a special file (a device such as ``/dev/null``, a FIFO, a socket): written
      through, not replaced; the content is first completed in an anonymous temporary
      file, then copied in (a FIFO blocks until a reader opens it).
    * a directory: ``IsADirectoryError``.

    A SIGTERM or SIGHUP during a write from the main thread removes the temporaries of
    every write under way, in any thread, before the default action ends the process;
    if the program set its own handler, that runs instead (an exception it raises makes
    the write remove its temporary, as any exception does). A SIGKILL, or a signal while
    only other threads write (handlers install from the main thread alone), can leave a
    ``.NAME.*.tmp`` file beside the target: it is safe to delete. Errors name ``path``
    as given, never the temporary.

    Parameters
    ----------
    path : str or path-like
        Where to write.
    write : callable
        Called once with a binary file object open for writing.
    suffix : str, default ""
        Put in the temporary file's name before ``.tmp``.

    Returns
    -------
    pathlib.Path
        ``path``, as given.

    Examples
    --------
    >>> import os, tempfile
    >>> from geodesic_tda._io import atomic_write
    >>> p = atomic_write(os.path.join(tempfile.mkdtemp(), "a.txt"), lambda fh: fh.write(b"hi"))
    >>> p.read_bytes()
    b'hi'
    """
    path = Path(path)
    target, existing = _target(path)
    if target is None:
        _write_through(path, write)
        return path
    directory = target.parent
    if not directory.is_dir():
        via = f" (the link's target {str(target)!r})" if target != path else ""
        raise FileNotFoundError(
            errno.ENOENT, f"cannot write {str(path)!r}{via}: directory {str(directory)!r} does not exist"
        )
    if existing is not None and not os.access(target, os.W_OK):
        raise PermissionError(errno.EACCES, f"cannot write {str(path)!r}: the file is not writable")
    mode = stat.S_IMODE(existing.st_mode) if existing is not None else 0o666 & ~_umask()
    with _cleanup_on_signal():
        try:
            with _live_lock:  # registered at once: a signal handler sees every temporary
                fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix + ".tmp", dir=directory)
                _live.add(tmp)
        except OSError as exc:
            raise _renamed(exc, path) from None
        try:
            try:
                os.fchmod(fd, mode)  # mkstemp makes the file private (0600)
                with os.fdopen(fd, "wb") as fh:
                    write(fh)
                    fh.flush()
                    os.fsync(fh.fileno())
                os.replace(tmp, target)
            except OSError as exc:
                if exc.filename in (None, tmp) and exc.filename2 in (None, tmp, str(target)):
                    raise _renamed(exc, path) from None
                raise
        except BaseException:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
            raise
        finally:
            with _live_lock:
                _live.discard(tmp)
    return path


def _target(path: Path) -> tuple[Path | None, os.stat_result | None]:
    """The regular file a write to ``path`` replaces, after symbolic links, and its status
    (``None`` if there is none yet); ``(None, status)`` for a file to write through: a
    special file, or a link that names no file (``/proc/self/fd/1`` to a pipe)."""
    try:
        existing = os.stat(path)  # follows links
    except FileNotFoundError:
        existing = None
    except OSError as exc:  # a link loop, a file where a directory is expected, ...
        raise _renamed(exc, path) from None
    if existing is not None and stat.S_ISDIR(existing.st_mode):
        raise IsADirectoryError(errno.EISDIR, f"cannot write {str(path)!r}: it is a directory")
    if existing is not None and not stat.S_ISREG(existing.st_mode):
        return None, existing
    target = path
    for _ in range(40):  # the kernel's own limit on links in a path
        if not target.is_symlink():
            break
        target = target.parent / os.readlink(target)
    else:
        raise OSError(errno.ELOOP, f"cannot write {str(path)!r}: too many levels of symbolic links")
    if existing is not None and target != path:
        try:
            found = os.stat(target)
        except OSError:
            return None, existing
        if (found.st_dev, found.st_ino) != (existing.st_dev, existing.st_ino):
            return None, existing
    return target, existing


def _write_through(path: Path, write) -> None:
    """Complete the content in an anonymous temporary file, then copy it into the
    special file ``path`` (written to, never replaced)."""
    try:
        with tempfile.TemporaryFile() as buf:
            write(buf)
            buf.flush()
            buf.seek(0)
            with open(path, "wb") as out:
                shutil.copyfileobj(buf, out)
    except OSError as exc:
        if exc.filename in (None, str(path)):
            raise _renamed(exc, path) from None
        raise


def _renamed(exc: OSError, path: Path) -> OSError:
    """``exc`` (same type and errno) with a message naming ``path``, not a temporary."""
    message = f"cannot write {str(path)!r}: {exc.strerror or exc}"
    return type(exc)(exc.errno, message) if exc.errno else type(exc)(message)


# -- SIGTERM / SIGHUP: remove the temporaries of the writes under way ------------------------
_live: set[str] = set()  # temporaries of the writes under way, in every thread
_live_lock = threading.RLock()  # re-entrant: the handler runs in the main thread
_previous: dict[int, object] = {}  # the handler each signal had before ours
_SIGNALS = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP") if hasattr(signal, name))


def _on_signal(signum, frame):
    previous = _previous.get(signum, signal.SIG_DFL)
    if callable(previous):  # the program's own handler decides; if it raises, the write's
        previous(signum, frame)  # cleanup removes its temporary
        return
    with _live_lock:
        for tmp in list(_live):
            try:
                os.unlink(tmp)
            except OSError:
                pass
        _live.clear()
    signal.signal(signum, signal.SIG_DFL)
    os.kill(os.getpid(), signum)  # the default action: the process ends by this signal


@contextmanager
def _cleanup_on_signal():
    """Install :func:`_on_signal` for SIGTERM and SIGHUP while the block runs, from the main
    thread only (where Python allows it), unless the signal is ignored or already ours."""
    installed = []
    if threading.current_thread() is threading.main_thread():
        for signum in _SIGNALS:
            old = signal.getsignal(signum)
            if old is _on_signal or old is None or old == signal.SIG_IGN:
                continue  # nested, set outside Python, or ignored: leave it
            _previous[signum] = old
            signal.signal(signum, _on_signal)
            installed.append((signum, old))
    try:
        yield
    finally:
        for signum, old in installed:
            signal.signal(signum, old)
