"""jaccli's cache: a store of entries, each a JSON object under a key. It finds, reads and
writes entries and knows nothing of what they hold; the readers (:mod:`jaccli.robotfile`)
decide what a key is made of, what an entry holds and whether it is still good.

* where: ``$XDG_CACHE_HOME/jaccli`` (an absolute ``XDG_CACHE_HOME``), else
  ``~/.cache/jaccli``; one file ``<key>.json`` per entry;
* key: SHA-256 of the store's format, jaccli's version, the reader's parts (the kind of
  entry and what else selects it) and a text (a file's content, not its name or time, so
  an edited file gets another key), so another version never reads an entry;
* an entry holds its format, its key and its source (the SHA-256 of the text it was built
  from) beside what the reader stored, and is read back only when all three fit (the
  source compared with the text the reader has now, on every read), the file is at most
  :data:`MAX_ENTRY` bytes and is a JSON object; anything else (corrupt, truncated,
  unreadable, a directory, another file's entry under this key) is no entry;
* the folder must be the user's own and not writable by group or others; another is not
  used (one warning on stderr, then the run goes on without the cache). Folders the
  store creates are mode 0700, whatever the umask;
* written atomically: a temporary file in the same directory, then ``os.replace``, so a
  reader sees a whole entry or none, and concurrent runs are safe; a failure to write
  (read-only, full, no home) is ignored. The store never causes an error;
* the :data:`MAX_ENTRIES` entries used last (written or read) are kept; the trim counts
  and deletes only regular files (never a symlink) named ``<64 hex digits>.json`` whose
  content is an entry of the store under that name: nothing else in the folder is touched;
* ``JACCLI_NO_CACHE=1`` (or ``--no-cache``, which the readers honour) turns it off,
  reading and writing.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import stat
import sys
from pathlib import Path

from ._version import __version__

FORMAT = 1  # bump when an entry's layout changes
MAX_ENTRY = 4 << 20  # bytes; a larger file in the cache is not an entry of ours
MAX_ENTRIES = 256  # entries kept; the least recently used go first
ENV = "JACCLI_NO_CACHE"
NAME = re.compile(r"[0-9a-f]{64}\.json")  # an entry's file name
_refused: set[str] = set()  # folders already warned about (once each per process)


def enabled() -> bool:
    """False when ``JACCLI_NO_CACHE`` is set to anything but empty or 0."""
    return os.environ.get(ENV, "") in ("", "0")


def directory() -> Path:
    """``$XDG_CACHE_HOME/jaccli``, or ``~/.cache/jaccli`` (a relative XDG_CACHE_HOME is
    ignored, as the XDG spec asks)."""
    base = os.environ.get("XDG_CACHE_HOME", "")
    root = Path(base) if base and os.path.isabs(base) else Path.home() / ".cache"
    return root / "jaccli"


def key(text: str, *parts) -> str:
    """The key of ``text`` under the reader's ``parts`` (JSON values: a kind, options)."""
    head = json.dumps([FORMAT, __version__, *parts]).encode("utf-8")
    return hashlib.sha256(head + b"\0" + text.encode("utf-8", "surrogatepass")).hexdigest()


def source(text: str) -> str:
    """The digest an entry of ``text`` is bound to: SHA-256 of its UTF-8."""
    return hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()


def _safe(folder: Path) -> bool:
    """True when ``folder`` is missing (the store will create it) or is a directory of the
    user's own that neither group nor others can write; else warns once and is False."""
    try:
        st = os.stat(folder)
    except FileNotFoundError:
        return True
    except OSError:
        return False
    why = ("is not a directory" if not stat.S_ISDIR(st.st_mode)
           else "belongs to another user" if hasattr(os, "getuid") and st.st_uid != os.getuid()
           else "is writable by group or others" if st.st_mode & 0o022 else None)
    if why is None:
        return True
    if str(folder) not in _refused:
        _refused.add(str(folder))
        print(f"Warning: the cache folder {folder} {why}; running without the cache "
              f"(fix it, or set {ENV}=1)", file=sys.stderr)
    return False


def _makedirs(folder: Path) -> None:
    """Create ``folder`` and its missing parents, each mode 0700 whatever the umask."""
    missing = []
    p = folder
    while not p.exists():
        missing.append(p)
        if p.parent == p:
            break
        p = p.parent
    for p in reversed(missing):
        try:
            os.mkdir(p, 0o700)
        except FileExistsError:
            continue
        os.chmod(p, 0o700)


def _read(path: Path) -> dict | None:
    """The JSON object in the regular file ``path`` (not followed if a symlink), or None."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
        with os.fdopen(fd, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
                return None
            raw = fh.read(MAX_ENTRY + 1)
        entry = json.loads(raw) if len(raw) <= MAX_ENTRY else None
    except (OSError, ValueError, RecursionError):
        return None
    return entry if isinstance(entry, dict) else None


def _ours(entry: dict | None, k: str) -> bool:
    return entry is not None and entry.get("format") == FORMAT and entry.get("key") == k


def get(k: str, text: str) -> dict | None:
    """The entry stored under key ``k`` and built from ``text``, marked as used, or None
    (no good entry, an entry of another text, an unsafe folder, or the cache off)."""
    if not enabled():
        return None
    folder = directory()
    if not _safe(folder):
        return None
    path = folder / f"{k}.json"
    entry = _read(path)
    if not (_ours(entry, k) and entry is not None and entry.get("source") == source(text)):
        return None
    try:
        os.utime(path, follow_symlinks=False)  # used now: :func:`_trim` keeps the entries used last
    except (OSError, NotImplementedError):
        pass
    return entry


def put(k: str, text: str, entry: dict) -> None:
    """Store ``entry`` (JSON data) under key ``k``, with the format, the key and the
    source of ``text``."""
    if not enabled():
        return
    import tempfile  # only on a cold call

    tmp = None
    try:
        folder = directory()
        if not _safe(folder):
            return
        _makedirs(folder)
        if not _safe(folder):
            return
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{k[:16]}.", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump({"format": FORMAT, "key": k, "source": source(text), **entry}, fh, allow_nan=False)
        os.replace(tmp, folder / f"{k}.json")
        tmp = None
        _trim(folder)
    except (OSError, ValueError, TypeError, RecursionError):
        pass
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


def _trim(folder: Path) -> None:
    """Keep the :data:`MAX_ENTRIES` entries used last (written, or read by :func:`get`).

    Candidates are regular files (``lstat``: a symlink is never one) named like an entry;
    one is deleted only when its content is an entry of ours under its own name."""
    aged = []
    with os.scandir(folder) as it:
        for e in it:
            if NAME.fullmatch(e.name) and e.is_file(follow_symlinks=False):
                try:
                    aged.append((e.stat(follow_symlinks=False).st_mtime, e.name))
                except OSError:
                    pass
    if len(aged) <= MAX_ENTRIES:
        return
    for _, name in sorted(aged)[:len(aged) - MAX_ENTRIES]:
        path = folder / name
        if _ours(_read(path), name[:-5]):
            try:
                path.unlink()
            except OSError:
                pass
