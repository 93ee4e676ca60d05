"""The cache of compiled URDF chains, so that the second call on a URDF starts as fast as
a chain-form file (no lxml, no yourdfpy), and of parsed YAML robot files, so that the
second call on one (a built-in robot included) does not import pyyaml.

A URDF's chain is kept as the chain-form document ``jaccli export`` writes
(:func:`jaccli.chainfile.export_document`), in JSON, in one file per entry:

* where: ``$XDG_CACHE_HOME/jaccli`` (an absolute ``XDG_CACHE_HOME``), else
  ``~/.cache/jaccli``;
* key: SHA-256 of the cache format, jaccli's version, the kind of entry, ``--base``,
  ``--tip`` and the file's text (its content, not its name or time, so an edited file is read again);
* written atomically: a temporary file in the same directory, then ``os.replace``, so
  a reader sees a whole entry or none, and concurrent runs are safe;
* read back through the same validation and compilation as any chain-form file
  (:func:`jaccli.robotfile.compile_document`); anything wrong with an entry (corrupt,
  unreadable, another version, not valid) or with the directory (missing, read-only)
  means the URDF is read as if there were no cache. The cache never causes an error.
* ``JACCLI_NO_CACHE=1`` (or ``--no-cache``) turns it off, reading and writing.

A YAML robot file's entry is its parsed data (:func:`yaml_read`, :func:`yaml_write`),
with a digest of it, stored only after the data compiled and only when JSON holds it
exactly (mappings with string keys, lists, strings, finite numbers, booleans, null);
it is compiled on every call as if just parsed (validated too, except a built-in
robot's, as when parsed). An entry whose data fails to compile is parsed from the file
again and rewritten.

A URDF read without a cache entry is compiled, exported to that document and compiled
back from it, so the numbers are the same whether or not the entry was there (the
document's numbers round-trip exactly; they agree with the URDF's own chain to about
1e-15). What the chain form does not hold (the convention, the fixed joints folded into
each origin, notes, the tip link, warnings) is kept beside the document.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import replace
from pathlib import Path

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


def key(text: str, base: str | None, tip: str | None, kind: str = "urdf") -> str:
    from . import __version__

    head = json.dumps([FORMAT, __version__, kind, base, tip]).encode("utf-8")
    return hashlib.sha256(head + b"\0" + text.encode("utf-8", "surrogatepass")).hexdigest()


def urdf_chain(text: str, label: str, base: str | None = None, tip: str | None = None, use: bool = True):
    """The chain of a URDF from ``base`` to ``tip``, from the cache when it holds it."""
    use = use and enabled()
    k = key(text, base, tip)
    if use:
        chain = _read(k, label)
        if chain is not None:
            return chain
    from .errors import InputError
    from .urdf import load_urdf

    chain = load_urdf(text, label, base=base, tip=tip)
    entry = _entry(chain, k)
    try:
        compiled = _compile(entry, label)
    except InputError:  # a chain the chain form cannot hold: use it as it is, uncached
        return chain
    if use:
        _write(k, entry)
    return compiled


YAML_RULES = 1
"""Bump when jaccli/yamlfile.py changes what a YAML text parses to (or refuses): it is
part of a YAML entry's key, so entries written under other rules are not read."""


def _digest(data) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode("utf-8")).hexdigest()


def _yaml_key(text: str) -> str:
    return key(text, None, None, kind=f"yaml-{YAML_RULES}")


def yaml_read(text: str):
    """The parsed data of the YAML robot file ``text`` from the cache, or None (no entry,
    a damaged one, or the cache off). The entry's data must match the digest stored with
    it: data changed on disk is no entry, so cached data means what parsing the text
    gave, a built-in robot's included (whose data is not validated again)."""
    if not enabled():
        return None
    k = _yaml_key(text)
    try:
        entry = _load(k)
        if entry is not None and entry.get("digest") == _digest(entry.get("yaml")):
            _touch(k)
            return entry["yaml"]
    except Exception:  # noqa: BLE001 - a bad entry is no entry; the file is parsed instead
        pass
    return None


def yaml_copy(data):
    """A copy of parsed YAML ``data`` to store (taken before compiling, which must not
    change what is stored), or None when the cache is off or JSON does not hold the data
    exactly (:func:`_exact_in_json`: a date, a non-string key, NaN; parsed each time)."""
    if enabled() and _exact_in_json(data):
        return json.loads(json.dumps(data))
    return None


def yaml_write(text: str, data) -> None:
    """Store ``data`` (from :func:`yaml_copy`) as the parsed data of ``text``."""
    k = _yaml_key(text)
    _write(k, {"format": FORMAT, "key": k, "digest": _digest(data), "yaml": data})


def _exact_in_json(data, depth: int = 0) -> bool:
    """True when ``json.loads(json.dumps(data))`` is ``data``, types included."""
    if depth > 100:
        return False
    if data is None or type(data) in (str, bool, int):
        return True
    if type(data) is float:
        return math.isfinite(data)
    if type(data) is list:
        return all(_exact_in_json(x, depth + 1) for x in data)
    if type(data) is dict:
        return all(type(k) is str and _exact_in_json(v, depth + 1) for k, v in data.items())
    return False


def _entry(chain, k: str) -> dict:
    from .chainfile import export_document

    return {"format": FORMAT, "key": k, "convention": chain.convention, "warnings": list(chain.warnings),
            "rows": [{"folded": r.get("folded", []), "note": r.get("note"), "tip": r.get("tip")}
                     for r in chain.table],
            "robot": export_document(chain)}


def _compile(entry: dict, label: str):
    """The chain of an entry: its document validated and compiled as a chain-form file,
    then the convention, folded joints, notes, tip and warnings put back."""
    from .robotfile import compile_document

    chain = compile_document(entry["robot"], label)
    rows = entry["rows"]
    if len(rows) != len(chain.table):
        raise ValueError("rows do not match the chain")
    table = []
    for row, extra in zip(chain.table, rows):
        row = {**row, "folded": list(extra["folded"]), "note": extra["note"]}
        row.pop("tip", None)
        if extra.get("tip"):
            row["tip"] = str(extra["tip"])
        table.append(row)
    return replace(chain, convention=str(entry["convention"]), table=tuple(table),
                   warnings=tuple(str(w) for w in entry["warnings"]))


def _load(k: str):
    """The entry stored under key ``k`` as a dict (its format and key checked), or None."""
    with open(directory() / f"{k}.json", "rb") as fh:
        raw = fh.read(MAX_ENTRY + 1)
    entry = json.loads(raw) if len(raw) <= MAX_ENTRY else None
    return entry if isinstance(entry, dict) and entry.get("format") == FORMAT and entry.get("key") == k else None


def _read(k: str, label: str):
    """The cached chain for key ``k``, or None for anything short of a good entry."""
    try:
        entry = _load(k)
        if entry is None:
            return None
        chain = _compile(entry, label)
        _touch(k)
        return chain
    except Exception:  # noqa: BLE001 - a bad entry is no entry; the URDF is read instead
        return None


def _touch(k: str) -> None:
    """Mark entry ``k`` as just used (:func:`_trim` keeps those used last)."""
    try:
        os.utime(directory() / f"{k}.json")
    except OSError:
        pass


def _write(k: str, entry: dict) -> None:
    """Store ``entry`` atomically; any failure (read-only, full, missing home) is ignored."""
    import tempfile  # only on a cold call

    tmp = None
    try:
        folder = directory()
        folder.mkdir(parents=True, exist_ok=True, mode=0o700)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{k[:16]}.", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(entry, fh, allow_nan=False)
        os.replace(tmp, folder / f"{k}.json")
        tmp = None
        _trim(folder)
    except (OSError, ValueError, TypeError):
        pass
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


def _trim(folder: Path) -> None:
    """Keep the :data:`MAX_ENTRIES` entries used last (written or read: :func:`_touch`)."""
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
