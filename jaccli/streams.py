"""Writers for ``--batch``: a result per chunk of configurations, streamed.

:func:`batch_writer` maps a format to a :class:`BatchWriter`: JSON Lines (one object per
configuration, the fields of ``Result.report``), CSV rows (one header, then one row per
configuration, ASCII column names from :func:`csv_labels`), or, for ``table`` and
``latex``, one report after another through :data:`jaccli.output.WRITERS`. Numbers are
written as Python's ``repr`` (shortest round-trip digits), through orjson when it is
installed. The one-report writers are :mod:`jaccli.output`.
"""

from __future__ import annotations

import json
import sys

import numpy as np

from . import atomic
from .output import WRITERS, Field, Result, _no_matrix, to_jsonable, write_latex

def _orjson():
    try:
        import orjson
    except ImportError:  # optional: the same text, written more slowly
        return None
    return orjson


def _unlike_repr(flat: np.ndarray) -> np.ndarray:
    """Indices where orjson's text of a double differs from Python's ``repr``.

    Both write the shortest digits that round-trip; only the notation differs, and only
    for 1e-10 <= |x| < 1e-4 (orjson: ``0.00001``, ``1.5e-7``; Python: ``1e-05``,
    ``1.5e-07``). orjson writes non-finite numbers as ``null``.
    """
    a = np.abs(flat)
    return np.flatnonzero(~np.isfinite(flat) | ((a < 1e-4) & (a >= 1e-10)))


def number_texts(flat: np.ndarray) -> list[str]:
    """``repr`` of every double in ``flat`` (1-D), non-finite ones included (``nan``)."""
    orjson = _orjson()
    if orjson is None:
        return list(map(repr, flat.tolist()))
    texts = orjson.dumps(np.ascontiguousarray(flat), option=orjson.OPT_SERIALIZE_NUMPY).decode("ascii")[1:-1]
    texts = texts.split(",") if len(flat) else []
    for j in _unlike_repr(flat).tolist():
        texts[j] = repr(float(flat[j]))
    return texts


class BatchWriter:
    """Writes a batch chunk by chunk: ``write(result, Q, lines)`` per chunk of
    configurations (``Q`` (k, n), ``lines`` their input line numbers), ``close()`` at the
    end. Each chunk goes out in one write and is flushed, so a reader of the output
    always sees whole lines and sees them before the input ends; an interrupt waits for the
    chunk to be out (:func:`jaccli.atomic.whole_chunk`, which also counts the lines done)."""

    def __init__(self, chain, out, precision: int):
        self.chain, self.out, self.precision = chain, out, precision
        self.count = 0
        atomic.last_line = 0

    def write(self, result: Result, Q: np.ndarray, lines) -> None:
        text = self.text(result, Q, lines)
        with atomic.whole_chunk(lines[-1]):
            if text:
                self.out.write(text)
                self.out.flush()
        self.count += len(Q)

    def text(self, result: Result, Q: np.ndarray, lines) -> str:  # pragma: no cover - abstract
        raise NotImplementedError

    def close(self, result_for_header=None) -> None:
        """End of input; ``result_for_header()`` makes a Result when none was written."""


class JsonLinesWriter(BatchWriter):
    """JSON Lines: each line exactly the single-configuration ``--json`` object.

    The text is made as ``json.dumps`` makes it (``", "`` and ``": "`` separators, floats
    as ``repr``, non-finite numbers as null), but a chunk at a time: numeric fields fill
    a per-line template, the rest go through ``json.dumps`` per configuration.
    """

    def text(self, result: Result, Q: np.ndarray, lines) -> str:
        k = len(Q)
        # The keys in the order Result.report puts them; constants win over fields.
        values = {"robot": self.chain.name, "joints": self.chain.variables, "q": Q}
        values.update(result.fields)
        values.update(result.constants)
        varying = {"q"} | (set(result.fields) - set(result.constants))
        template, numeric, groups = [], [], []  # groups: per line, ("n", offset, width) or ("o", texts)
        width = 0
        for n, (key, v) in enumerate(values.items()):
            template.append((("{" if n == 0 else ", ") + json.dumps(key) + ": ").replace("%", "%%"))
            if key not in varying:
                template.append(json.dumps(to_jsonable(v), allow_nan=False).replace("%", "%%"))
            elif isinstance(v, np.ndarray) and v.dtype.kind == "f":
                block = v.reshape(k, -1)
                numeric.append(block)
                groups.append(("n", width, block.shape[1]))
                width += block.shape[1]
                template.append(_skeleton(v.shape[1:]))
            else:
                groups.append(("o", [json.dumps(to_jsonable(v[i]), allow_nan=False) for i in range(k)]))
                template.append("%s")
        template = "".join(template) + "}\n"
        flat = np.concatenate(numeric, axis=1).ravel()
        texts = number_texts(flat)
        if not np.isfinite(flat).all():  # to_jsonable writes them as null
            for j in np.flatnonzero(~np.isfinite(flat)).tolist():
                texts[j] = "null"
        if all(g[0] == "n" for g in groups):  # one formatting operation for the chunk
            return (template * k) % tuple(texts)
        out = []
        for i in range(k):
            args = []
            for g in groups:
                if g[0] == "n":
                    args += texts[i * width + g[1]: i * width + g[1] + g[2]]
                else:
                    args.append(g[1][i])
            out.append(template % tuple(args))
        return "".join(out)


def _skeleton(shape: tuple) -> str:
    """``[[%s, %s], [%s, %s]]`` for shape (2, 2): where json.dumps puts each number."""
    if not shape:
        return "%s"
    inner = _skeleton(shape[1:])
    return "[" + ", ".join([inner] * shape[0]) + "]"


class CsvBatchWriter(BatchWriter):
    """A header (joint names, then every shown entry, ``J_vx_q1``), one row per
    configuration: the joint values, then the single-configuration csv matrices
    flattened row by row. Full precision (Python's ``repr`` of each double)."""

    def __init__(self, chain, out, precision: int):
        super().__init__(chain, out, precision)
        self.header = None
        self.write_header = True  # False: rows only (--no-header)

    def _start(self, result: Result) -> str:
        if not (result.csv or result.show):
            raise _no_matrix()
        labels = list(self.chain.variables)
        for f in result.csv or result.show:
            labels += csv_labels(f, np.atleast_2d(result.matrix(f.name, 0)).shape)
        self.header = ",".join(labels)
        return self.header + "\n" if self.write_header else ""

    def text(self, result: Result, Q: np.ndarray, lines) -> str:
        head = "" if self.header is not None else self._start(result)
        k = len(Q)
        try:
            blocks = [np.asarray(result.values(f.name), dtype=float).reshape(k, -1) for f in result.csv or result.show]
        except (TypeError, ValueError):
            from .errors import InputError

            raise InputError("--batch --format csv writes numbers, and this result is not all numbers; "
                             "use --format json") from None
        table = np.concatenate([Q] + blocks, axis=1)
        return head + csv_rows(table)

    def close(self, result_for_header=None) -> None:
        if self.header is None and result_for_header is not None:
            self.out.write(self._start(result_for_header()))
            self.out.flush()


def csv_rows(table: np.ndarray) -> str:
    """Rows of ``table`` (k, c) as csv lines, each number as Python's ``repr``."""
    k, c = table.shape
    orjson = _orjson()
    if orjson is None or not k or not c:
        return ((",".join(["%s"] * c) + "\n") * k) % tuple(number_texts(table.ravel()))
    # orjson writes the flat array as "[v0,v1,...]": make every c-th comma a newline.
    flat = np.ascontiguousarray(table).ravel()
    raw = orjson.dumps(flat, option=orjson.OPT_SERIALIZE_NUMPY)
    buf = np.frombuffer(raw, dtype=np.uint8).copy()
    commas = np.flatnonzero(buf == ord(","))
    buf[commas[c - 1::c]] = ord("\n")
    buf[-1] = ord("\n")
    body = buf[1:].tobytes()
    odd = _unlike_repr(flat)
    if odd.size:  # splice in repr where the notation differs (positions in body = raw - 1)
        starts = np.concatenate(([0], commas))  # value j starts after separator j-1
        ends = np.concatenate((commas, [len(raw) - 1])) - 1
        pieces, pos = [], 0
        for j in odd.tolist():
            pieces += [body[pos:starts[j]], repr(float(flat[j])).encode()]
            pos = ends[j]
        pieces.append(body[pos:])
        body = b"".join(pieces)
    return body.decode("ascii")


GREEK = {"σ": "sigma", "τ": "tau", "ω": "w", "ξ": "xi", "φ": "phi", "θ": "theta", "ψ": "psi", "κ": "kappa",
         "λ": "lambda", "q̇": "qdot"}


def ascii_name(text: str) -> str:
    """``σ_min`` → ``sigma_min``: Greek letters spelt out, anything else not ASCII dropped."""
    for letter, name in GREEK.items():
        text = text.replace(letter, name)
    return text.encode("ascii", "ignore").decode("ascii")


def csv_labels(f: Field, shape: tuple) -> list[str]:
    """Column names for a shown field of per-configuration ``shape`` (rows, cols):
    ``NAME_ROW_COL`` from the field's ``keys`` or labels (their first word; 1-based
    indices where a label is empty), without the row or the column part when there is
    only one. Always ASCII (``measures_sigma_min``, as JSON's ``sigma_min``)."""
    rows, cols = shape[0], int(np.prod(shape[1:]))

    def label(names, k, count):
        if count == 1:
            return ""
        text = names[k].split()[0] if k < len(names) and names[k].split() else ""
        return ascii_name(text).replace(",", "").replace('"', "") or str(k + 1)

    out = []
    for r in range(rows):
        for c in range(cols):
            parts = [f.name, label(f.keys or f.rows, r, rows), label(f.cols, c, cols)]
            out.append("_".join(p for p in parts if p))
    return out


class ReportsWriter(BatchWriter):
    """Table or latex: each configuration written as on its own, a blank line between."""

    def __init__(self, chain, out, precision: int, fmt: str):
        super().__init__(chain, out, precision)
        self.fmt = fmt

    def write(self, result: Result, Q: np.ndarray, lines) -> None:
        for i, q in enumerate(Q):
            report = result.report(i, self.chain, q)
            with atomic.whole_chunk(lines[i]):  # a report at a time: a chunk of tables takes long
                if self.count:
                    self.out.write("\n")
                if self.fmt == "latex":  # one align* per configuration; amsmath said once
                    write_latex(report, self.out, self.precision, preamble=not self.count)
                else:
                    WRITERS[self.fmt](report, self.out, self.precision)
                self.out.flush()
            self.count += 1


def batch_writer(fmt: str, chain, out=None, precision: int = 6, header: bool = True) -> BatchWriter:
    """The :class:`BatchWriter` for ``fmt`` (json: JSON Lines; csv: a header, unless not
    ``header``, and rows; table/latex: one report per configuration)."""
    out = out or sys.stdout
    if fmt == "json":
        return JsonLinesWriter(chain, out, precision)
    if fmt == "csv":
        writer = CsvBatchWriter(chain, out, precision)
        writer.write_header = header
        return writer
    return ReportsWriter(chain, out, precision, fmt)
