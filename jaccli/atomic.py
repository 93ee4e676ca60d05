"""Output that is whole or not there at all.

:func:`replacing`: an output file (a picture, a grade csv) is written under a temporary
name in its own folder and renamed over the target only when complete, so a run that
fails (bad input found late, a full disk, an interrupt) leaves the previous file as it was.

:func:`whole_chunk`: a chunk of a batch's output is written with SIGINT and SIGTERM held
back, so an interrupted batch stops at the end of a chunk (whole lines), and
:data:`last_line` says which input line's output was written last (for the message that
says how far a run got).
"""

from __future__ import annotations

import os
import signal
import stat
from contextlib import contextmanager

from .errors import InputError, WriteError

#: The input line whose output was last written whole by :func:`whole_chunk`: None when
#: no batch is running, 0 when one is but no line of its output has been written yet.
last_line: int | None = None

_HELD = {getattr(signal, name) for name in ("SIGINT", "SIGTERM") if hasattr(signal, name)}


@contextmanager
def whole_chunk(line: int):
    """Write a chunk of a batch's output inside: SIGINT and SIGTERM wait until the block
    ends (they are then delivered, and their handlers run), and when it ends without an
    exception :data:`last_line` becomes ``line``, the input line of the chunk's last
    configuration. Write and flush the chunk inside, so what has gone out ends at a
    whole line. Where signals cannot be held (not POSIX), only the count is kept."""
    global last_line
    held = hasattr(signal, "pthread_sigmask")
    if held:
        signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
    try:
        yield
        last_line = int(line)
    finally:
        if held:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, _HELD)


def _kind(mode: int) -> str:
    return ("a directory" if stat.S_ISDIR(mode) else "a named pipe (FIFO)" if stat.S_ISFIFO(mode)
            else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "not a regular file")


@contextmanager
def replacing(path, where: str | None = None):
    """Yield a temporary file name next to ``path`` (same folder, same extension, so a
    writer that goes by the extension still does); when the block ends without an
    exception the file is flushed to disk and renamed over ``path`` (``os.replace``:
    readers see the old file or the new one, never part of one). On any exception,
    an interrupt included, the temporary file is removed and ``path`` is untouched.

    ``path`` a symbolic link: the file it points to is replaced, the link kept. The new
    file gets the previous file's permissions, or those ``open`` would give a new one.
    ``path`` is ``os.devnull``: written directly, and the output discarded.

    Errors name ``where`` (default: ``path``): a target that is a directory or another
    non-regular file, or a place where no file can be made (no such folder, no
    permission, a path under a regular file), is an :class:`InputError` (exit 2) before
    anything is written; a fault while writing or renaming (a full disk, an I/O error)
    is a :class:`WriteError` (exit 74).
    """
    import tempfile

    where = where or os.fspath(path)
    target = os.path.realpath(os.fspath(path))
    try:
        st = os.stat(target)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise InputError(f"cannot write {where}: {exc.strerror or exc}") from None
    if st is not None and not stat.S_ISREG(st.st_mode):
        if target == os.devnull:
            yield target
            return
        raise InputError(f"cannot write {where}: it is {_kind(st.st_mode)}, not a regular file")
    folder, name = os.path.split(target)
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{name}.", suffix=".tmp" + os.path.splitext(name)[1])
    except OSError as exc:
        raise InputError(f"cannot write {where}: {exc.strerror or exc}") from None
    replaced = False
    try:
        os.close(fd)
        try:
            yield tmp
            os.chmod(tmp, stat.S_IMODE(st.st_mode) if st is not None else 0o666 & ~_umask())
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
            os.replace(tmp, target)
            replaced = True
        except OSError as exc:
            raise WriteError(where, exc.strerror or str(exc)) from None
    finally:
        if not replaced:
            try:
                os.unlink(tmp)
            except OSError:
                pass


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask
