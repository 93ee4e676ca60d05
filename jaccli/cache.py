"""jaccli's cache: a store of entries, each a JSON object under a key. It finds, reads and
writes entries and knows nothing of what they hold; the readers (:mod:`jaccli.robotfile`)
decide what a key is made of, what an entry holds and whether it is still good.

* where: ``$XDG_CACHE_HOME/jaccli`` (an absolute ``XDG_CACHE_HOME``), else
  ``~/.cache/jaccli``; one file ``<key>.json`` per entry;
* key: SHA-256 of the store's format, jaccli's version, the reader's parts (the kind of
  entry and what else selects it) and a text (a file's content, not its name or time, so
  an edited file gets another key), so another version never reads an entry;
* an entry holds its format and key beside what the reader stored, and is read back
  only when both fit, the file is at most :data:`MAX_ENTRY` bytes and is a JSON object;
  anything else (corrupt, truncated, unreadable, a directory) is no entry;
* written atomically: a temporary file in the same directory, then ``os.replace``, so a
  reader sees a whole entry or none, and concurrent runs are safe; a failure to write
  (read-only, full, no home) is ignored. The store never causes an error;
* the :data:`MAX_ENTRIES` entries used last (written or read) are kept;
* ``JACCLI_NO_CACHE=1`` (or ``--no-cache``, which the readers honour) turns it off,
  reading and writing.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from ._version import __version__

FORMAT = 1  # bump when an entry's layout changes
MAX_ENTRY = 4 << 20  # bytes; a larger file in the cache is not an entry of ours
MAX_ENTRIES = 256  # entries kept; the least recently used go first
ENV = "JACCLI_NO_CACHE"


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


def get(k: str) -> dict | None:
    """The entry stored under key ``k``, marked as used, or None (no good entry, or the
    cache off)."""
    if not enabled():
        return None
    path = directory() / f"{k}.json"
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_ENTRY + 1)
        entry = json.loads(raw) if len(raw) <= MAX_ENTRY else None
    except (OSError, ValueError, RecursionError):
        return None
    if not (isinstance(entry, dict) and entry.get("format") == FORMAT and entry.get("key") == k):
        return None
    try:
        os.utime(path)  # used now: :func:`_trim` keeps the entries used last
    except OSError:
        pass
    return entry


def put(k: str, entry: dict) -> None:
    """Store ``entry`` (JSON data) under key ``k``, with the format and the key."""
    if not enabled():
        return
    import tempfile  # only on a cold call

    tmp = None
    try:
        folder = directory()
        folder.mkdir(parents=True, exist_ok=True, mode=0o700)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{k[:16]}.", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump({"format": FORMAT, "key": k, **entry}, fh, allow_nan=False)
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
    """Keep the :data:`MAX_ENTRIES` entries used last (written, or read by :func:`get`)."""
    entries = list(folder.glob("*.json"))
    if len(entries) <= MAX_ENTRIES:
        return
    def age(p):
        try:
            return p.stat().st_mtime
        except OSError:
            return 0.0
    for p in sorted(entries, key=age)[:len(entries) - MAX_ENTRIES]:
        try:
            p.unlink()
        except OSError:
            pass
