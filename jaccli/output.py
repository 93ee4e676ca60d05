"""Every way jaccli writes a result: one registry, :data:`WRITERS`.

A command builds a :class:`Report`: ``data``, the JSON object (fields documented per
command, schemas under ``schemas/``), and ``blocks``, labelled matrices for people
(table), homework (latex) and spreadsheets (csv). Writers never compute anything.

* ``table``: rich tables, colour only on a terminal, ``NO_COLOR`` respected.
* ``json``: one object, full double precision (non-finite numbers become null).
* ``csv``: the bare matrices, full precision, a blank line between blocks.
* ``latex``: one ``align*`` (amsmath), ``SYMBOL &= \\begin{bmatrix} … \\end{bmatrix}`` per
  block or per named row, a scalar as a scalar (a ``tabular`` for a table block, outside it).
* ``yaml``: ``data`` as a YAML document (``dh --format yaml`` writes a robot file so).

The writers for ``--batch`` (JSON Lines, CSV rows, streamed) are :mod:`jaccli.streams`.

A block's entries are numbers, or strings (``--symbolic`` closed forms, already in the
format's notation), which every writer writes as they are (csv quotes them).
"""

from __future__ import annotations

import json
import math
import os
import re
import sys
from typing import Any, Callable

import numpy as np

from .rows import ROWS

FORMATS = ("table", "json", "csv", "latex")
TWIST_ROWS = list(ROWS)
T_ROWS = ["x", "y", "z", ""]
T_COLS = ["n (x-axis)", "o (y-axis)", "a (z-axis)", "p (origin)"]
NOT_A_TERMINAL_WIDTH = 100_000  # table output to a file or pipe: no line is cut to fit


def _repr(self) -> str:
    """``Name(field=value, …)`` of a record with ``__slots__``."""
    return f"{type(self).__name__}(" + ", ".join(f"{k}={getattr(self, k)!r}" for k in self.__slots__) + ")"


# Records are plain classes with ``__slots__`` rather than dataclasses: making a dataclass
# costs about half a millisecond of start-up per class, on every run.


class Block:
    """A labelled matrix: ``title`` for tables, ``symbol`` for LaTeX.

    ``Block(title, symbol, data, rows, cols, kind="matrix", row_symbols=None)``;
    ``kind="tabular"``: a table of (LaTeX) strings, written by latex as a ``tabular`` with
    ``cols`` as its head and ``rows`` as its first column (``symbol`` heads that column).
    With ``row_symbols`` (one LaTeX name per row) LaTeX writes each row as its own
    equation (``\\tau_g = [...]``, ``\\det J = 0.5``) instead of one matrix.
    """

    __slots__ = ("title", "symbol", "data", "rows", "cols", "kind", "row_symbols")

    def __init__(self, title: str, symbol: str, data: Any, rows: list, cols: list, kind: str = "matrix",
                 row_symbols: list | None = None):
        self.title, self.symbol, self.data, self.rows, self.cols = title, symbol, data, rows, cols
        self.kind, self.row_symbols = kind, row_symbols

    __repr__ = _repr


class Field:
    """How to show one per-configuration field as a labelled matrix (see :class:`Result`).

    ``Field(name, title, symbol, rows, cols, row_symbols=None, keys=None)``
    (``row_symbols``: see :class:`Block`); ``keys``: ASCII names of the rows for csv
    headers, as JSON names them (``sigma_min``), instead of the rows' table labels.
    """

    __slots__ = ("name", "title", "symbol", "rows", "cols", "row_symbols", "keys")

    def __init__(self, name: str, title: str, symbol: str, rows: list, cols: list, row_symbols: list | None = None,
                 keys: list | None = None):
        self.name, self.title, self.symbol, self.rows, self.cols = name, title, symbol, rows, cols
        self.row_symbols, self.keys = row_symbols, keys

    __repr__ = _repr


class Result:
    """What a per-configuration command computes for a batch ``Q`` of N configurations.

    ``Result(fields, constants={}, show=[], matrices={}, lines=None, warnings=[])``. ``fields``:
    per-configuration values (arrays with leading axis N, or lists of N), written to
    JSON under their names. ``constants``: the same for every configuration
    (``frame``). ``matrices``: per-configuration arrays shown but not written to JSON
    under that name. ``show``: the fields or matrices shown as labelled matrices in
    table/latex/csv output. ``lines(i)``: optional lines for people about configuration
    i (table output only). ``warnings``: ``(i, message, failed)`` for configuration i, written
    on stderr (``Warning: line N: …`` in a batch); ``failed`` marks a result that does not
    do what was asked (an unreachable twist), which makes the command exit 1. ``csv``: the
    fields a ``--batch`` csv row holds, when not the shown ones (numbers only: a flag as
    0/1 where the table says it in words).
    """

    __slots__ = ("fields", "constants", "show", "matrices", "lines", "warnings", "csv")

    def __init__(self, fields: dict, constants: dict | None = None, show: list[Field] | None = None,
                 matrices: dict | None = None, lines: Callable[[int], Any] | None = None, warnings: list | None = None,
                 csv: list[Field] | None = None):
        self.fields, self.constants = fields, {} if constants is None else constants
        self.show, self.matrices = [] if show is None else show, {} if matrices is None else matrices
        self.lines, self.warnings, self.csv = lines, [] if warnings is None else warnings, csv

    __repr__ = _repr

    def values(self, name: str):
        """The shown matrix or field ``name`` for every configuration (leading axis N)."""
        return self.matrices[name] if name in self.matrices else self.fields[name]

    def matrix(self, name: str, i: int) -> np.ndarray:
        return self.values(name)[i]

    def report(self, i: int, chain, q) -> "Report":
        """The single-configuration Report for configuration ``i`` with values ``q``."""
        return self.report_with(i, {"robot": chain.name, "joints": chain.variables, "q": q}, [q_line(chain, q)])

    def report_with(self, i: int, data: dict, header: list) -> "Report":
        """The Report of configuration ``i``: ``data`` then its fields and the constants."""
        data = dict(data)
        data.update({k: v[i] for k, v in self.fields.items()})
        data.update(self.constants)
        blocks = [Block(f.title, f.symbol, self.matrix(f.name, i), f.rows, f.cols, row_symbols=f.row_symbols)
                  for f in self.show]
        extra = list(self.lines(i)) if self.lines else []
        return Report(data, blocks, header=header, footer=extra)


def q_line(chain, q) -> str:
    """``Planar 2R: q1 = 0.523599 rad (30°), …`` for the head of a table."""
    parts = []
    for joint, v in zip(chain.variable_joints, q):
        if joint.type == "revolute":
            parts.append(f"{joint.name} = {v:.6g} rad ({math.degrees(v):.6g}°)")
        else:
            parts.append(f"{joint.name} = {v:.6g}")
    return f"[bold]{escape_markup(chain.name)}[/bold]: " + ", ".join(parts)


def escape_markup(text: str) -> str:
    """Escape rich markup (``[…]``) without importing rich."""
    return text.replace("[", "\\[")


class Report:
    """What a command writes: ``Report(data, blocks=[], header=[], footer=[], status=0)``.

    ``data``: the JSON object; ``blocks``: labelled matrices; ``header``: lines above
    the tables; ``footer``: lines, or callables returning rich renderables; ``status``:
    the exit status once it is written (1: the result is not what was asked for, such as
    a path that stopped early; everything computed is still written).
    """

    __slots__ = ("data", "blocks", "header", "footer", "status")

    def __init__(self, data: dict, blocks: list[Block] | None = None, header: list | None = None,
                 footer: list | None = None, status: int = 0):
        self.data, self.blocks = data, [] if blocks is None else blocks
        self.header, self.footer = [] if header is None else header, [] if footer is None else footer
        self.status = status

    __repr__ = _repr


def to_jsonable(obj):
    """numpy arrays and scalars to lists and floats; NaN and ±inf to None."""
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, dict):
        return {k: to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if math.isfinite(f) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def fmt_number(x: float, precision: int) -> str:
    """Fixed-point with ``precision`` decimals; ``-0.000`` shows as ``0.000``."""
    if not math.isfinite(x):
        return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")
    s = f"{x:.{precision}f}"
    if s.startswith("-") and float(s) == 0:
        s = s[1:]
    return s


def write_json(report: Report, out, precision: int) -> None:
    out.write(json.dumps(to_jsonable(report.data), allow_nan=False) + "\n")


def _csv_cell(v) -> str:
    if isinstance(v, str):
        return '"' + v.replace('"', '""') + '"' if any(c in v for c in ',"\n') else v
    return repr(float(v))


def write_csv(report: Report, out, precision: int) -> None:
    chunks = []
    for block in report.blocks:
        chunks.append("\n".join(",".join(_csv_cell(v) for v in row) for row in np.atleast_2d(block.data)))
    out.write("\n\n".join(chunks) + "\n")


LATEX_NON_FINITE = {"inf": r"\infty", "-inf": r"-\infty", "nan": r"\mathrm{NaN}"}
LATEX_NEEDS = "% needs \\usepackage{amsmath} (align*, bmatrix)"
LATEX_MATRIX_COLUMNS = 10  # amsmath's MaxMatrixCols: a wider bmatrix needs the counter raised


def _latex_cell(v, precision: int) -> str:
    if isinstance(v, str):
        return v
    s = fmt_number(float(v), precision)
    if s in LATEX_NON_FINITE:
        return LATEX_NON_FINITE[s]
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _latex_value(rows: list[list[str]]) -> str:
    """A scalar as itself, anything else as a bmatrix (one row per line)."""
    if len(rows) == 1 and len(rows[0]) == 1:
        return rows[0][0]
    body = " \\\\\n".join("  " + " & ".join(row) for row in rows)
    return f"\\begin{{bmatrix}}\n{body}\n\\end{{bmatrix}}"


def latex_text(report: Report, precision: int, preamble: bool = True) -> str:
    """The blocks of ``report`` as one ``align*`` environment, one equation per block
    (or per row of a block with ``row_symbols``), each after a ``%`` comment with its
    title; no blank line inside. A ``tabular`` block stands between environments, a blank
    line either side. ``preamble``: begin with the comment line saying what it needs
    (amsmath) and, for a matrix of more than 10 columns, raise ``MaxMatrixCols``."""
    parts: list[str] = []
    equations: list[str] = []
    widest, aligned = 0, False

    def close():
        nonlocal aligned
        if equations:
            aligned = True
            parts.append("\\begin{align*}\n" + " \\\\\n".join(equations) + "\n\\end{align*}")
            equations.clear()

    for block in report.blocks:
        if block.kind == "tabular":
            close()
            parts.append(_tabular(block, lambda v: _latex_cell(v, precision)))
            continue
        cells = [[_latex_cell(v, precision) for v in row] for row in np.atleast_2d(block.data)]
        widest = max([widest] + [len(row) for row in cells])
        title = " ".join(str(block.title).split())
        if block.row_symbols:
            for k, (symbol, row) in enumerate(zip(block.row_symbols, cells)):
                comment = f"% {title}: {block.rows[k]}" if k < len(block.rows) else f"% {title}"
                equations.append(f"{comment}\n{symbol} &= {_latex_value([row])}")
        else:
            equations.append(f"% {title}\n{block.symbol} &= {_latex_value(cells)}")
    close()
    head = []
    if preamble and aligned:  # a tabular alone needs no amsmath
        head.append(LATEX_NEEDS)
    if widest > LATEX_MATRIX_COLUMNS:
        head.append(f"\\setcounter{{MaxMatrixCols}}{{{widest}}}")
    return "\n".join(head) + ("\n" if head else "") + "\n\n".join(parts) + "\n"


def write_latex(report: Report, out, precision: int, preamble: bool = True) -> None:
    out.write(latex_text(report, precision, preamble))


def _tabular(block: Block, cell) -> str:
    """A ``tabular`` block: a head row (``symbol`` then ``cols``), then each row's label and cells."""
    head = " & ".join([block.symbol] + list(block.cols))
    body = " \\\\\n".join("  " + " & ".join([label] + [cell(v) for v in row])
                            for label, row in zip(block.rows, block.data))
    spec = "l" + "r" * len(block.cols)
    return (f"% {block.title}\n\\begin{{tabular}}{{{spec}}}\n  {head} \\\\\n  \\hline\n{body}\n"
            "\\end{tabular}")


def write_yaml(report: Report, out, precision: int) -> None:
    """``data`` as a YAML document (full precision), each header line as a comment above it."""
    import yaml

    for line in report.header:
        out.write(f"# {line}\n")
    out.write(yaml.safe_dump(to_jsonable(report.data), sort_keys=False, default_flow_style=None,
                             allow_unicode=True, width=100))


def _broken_pipe() -> None:
    raise BrokenPipeError


def table_width(out) -> int | None:
    """The width tables are fitted to: ``COLUMNS`` when set (a terminal or not), else the
    terminal's width (None: rich asks the terminal), else no limit (a file or pipe)."""
    columns = os.environ.get("COLUMNS", "").strip()
    if columns.isdigit() and int(columns) > 0:
        return int(columns)
    if getattr(out, "isatty", lambda: False)():
        return None
    return NOT_A_TERMINAL_WIDTH


def console_for(out):
    """A rich Console on ``out`` at :func:`table_width`: colour only on a terminal
    (rich's rule; ``NO_COLOR`` respected), long lines never cut by rich."""
    from rich.console import Console

    console = Console(file=out, highlight=False, soft_wrap=True, width=table_width(out))
    console.on_broken_pipe = _broken_pipe  # rich would exit 1; the CLI stops quietly (exit 0)
    return console


def wrap_line(text: str, width: int) -> list[str]:
    """``text`` cut into lines of at most ``width`` characters, only at spaces, so that
    no number or word is ever split. A break after ``", "`` is preferred when it leaves the
    line at least half full (``q1 = 0.5 rad (30°), q2 = …`` breaks between joints).
    A word longer than ``width`` stays whole on a line of its own."""
    from rich.cells import cell_len

    lines = []
    while cell_len(text) > width:
        spaces = [m.start() for m in re.finditer(" ", text) if cell_len(text[:m.start()]) <= width]
        if not spaces:  # the first word is longer than the line: keep it whole
            cut = text.find(" ")
            if cut < 0:
                break
        else:
            commas = [k for k in spaces if text[k - 1] == "," and cell_len(text[:k]) >= width // 2]
            cut = commas[-1] if commas else spaces[-1]
        if not text[:cut].strip():
            break
        lines.append(text[:cut].rstrip())
        text = text[cut:].lstrip(" ")
    return lines + [text]


def _print_line(console, line) -> None:
    """A header or footer line, wrapped at spaces to the console width (markup kept)."""
    from rich.text import Text

    text = Text.from_markup(line)
    pieces = wrap_line(text.plain, console.width)
    if len(pieces) == 1:
        console.print(text)
        return
    pos, offsets = 0, []
    for piece in pieces:  # the offsets of the pieces in the plain text
        pos = text.plain.index(piece, pos)
        offsets.append(pos)
        pos += len(piece)
    offsets.append(len(text.plain))
    for a, b in zip(offsets, offsets[1:]):
        part = text[a:b]
        part.rstrip()
        console.print(part)


def wrap_expression(text: str, width: int) -> str:
    """A closed form (``a*c1 - b*s1*s2 + …``) on lines of at most ``width``: broken before
    a ``+`` or ``-`` between terms (outside parentheses), else at a space; a symbol or a
    number is never split."""
    if len(text) <= width:
        return text
    depth, breaks = 0, []
    for k, ch in enumerate(text):
        depth += (ch == "(") - (ch == ")")
        if depth == 0 and ch == " " and text[k + 1:k + 3] in ("+ ", "- "):
            breaks.append(k)
    if not breaks:
        return "\n".join(wrap_line(text, width))
    lines, start = [], 0
    for a, b in zip(breaks, breaks[1:] + [len(text)]):
        if b - start > width and a > start:
            lines.append(text[start:a])
            start = a + 1
    lines.append(text[start:])
    return "\n".join(piece for line in lines for piece in (wrap_line(line, width) if len(line) > width else [line]))


BOX = 3  # a column of a rich table (box style) takes its text width + 2 padding + 1 rule


def column_blocks(widths: list[int], fixed: int, width: int) -> list[tuple[int, int]]:
    """Split columns of text ``widths`` into consecutive blocks ``[(start, stop), …]``
    that each fit ``width`` beside ``fixed`` characters (the row-label column and the
    table's left edge), as numpy and MATLAB print a wide matrix. The fewest blocks
    that fit, as even in size as they can be (7 columns: 4 and 3, not 6 and 1)."""
    room = width - fixed
    greedy, start, used = [], 0, 0
    for c, w in enumerate(widths):
        if c > start and used + w + BOX > room:
            greedy.append((start, c))
            start, used = c, 0
        used += w + BOX
    greedy.append((start, len(widths)))
    k, n = len(greedy), len(widths)
    if k == 1:
        return greedy
    sizes = [n // k + (b < n % k) for b in range(k)]  # even sizes, the larger first
    bounds = [sum(sizes[:b]) for b in range(k + 1)]
    even = list(zip(bounds, bounds[1:]))
    if all(sum(widths[a:b]) + BOX * (b - a) <= room for a, b in even):
        return even
    return greedy


def _cell_text(v, precision: int) -> str:
    return v if isinstance(v, str) else fmt_number(float(v), precision)


def _block_tables(block: Block, precision: int, width: int):
    """The rich Tables of one block: one, or several column blocks labelled with the
    columns they hold when the matrix is wider than ``width``."""
    from rich.cells import cell_len
    from rich.markup import escape
    from rich.table import Table

    cells = [[_cell_text(v, precision) for v in row] for row in np.atleast_2d(block.data)]
    labels = [str(x) for x in block.rows]
    label_w = max([cell_len(x) for x in labels] + [0])
    fixed = 1 + label_w + BOX
    ncols = len(block.cols)
    room = max(width - fixed - BOX, 1)  # the widest one column may be

    def natural(c):
        texts = [block.cols[c]] + [line for row in cells for line in row[c].split("\n")]
        return max(cell_len(t) for t in texts)

    widths = []
    for c in range(ncols):
        if natural(c) > room:  # a long closed form: wrapped between its terms
            for row in cells:
                row[c] = wrap_expression(row[c], room)
        widths.append(natural(c))
    parts = column_blocks(widths, fixed, width) if ncols else [(0, 0)]
    tables = []
    for a, b in parts:
        title = block.title if len(parts) == 1 else block_title(block.title, list(block.cols), a, b)
        table = Table(show_lines=False)
        table.add_column("", style="bold", justify="right", no_wrap=True)
        for c in range(a, b):
            table.add_column(escape(block.cols[c]), justify="right", no_wrap=True)
        for label, row in zip(labels, cells):
            table.add_row(escape(label), *(escape(v) for v in row[a:b]))
        tables.append((title, table, fixed + sum(widths[a:b]) + BOX * (b - a)))
    return tables


def write_table(report: Report, out, precision: int) -> None:
    """Rich tables fitted to :func:`table_width`: a matrix wider than it is printed in
    labelled column blocks, header and footer lines wrap at spaces; a number, a joint
    name or a symbol is never split across lines. To a file or pipe without ``COLUMNS``
    nothing is fitted (each table keeps its natural width)."""
    from rich.markup import escape

    console = console_for(out)
    for line in report.header:
        _print_line(console, line)
    for block in report.blocks:
        for title, table, natural in _block_tables(block, precision, console.width):
            _print_line(console, f"[italic]{escape(title)}[/italic]" if title else "")
            width = console.width
            if natural > width:  # one column wider than the screen: let the terminal wrap it
                console.width = natural
            console.print(table)
            console.width = width
    for line in report.footer:
        if callable(line):
            _print_renderable(console, line())
        else:
            _print_line(console, line)


def _print_renderable(console, renderable) -> None:
    """A rich renderable. A Table's title goes first as a line of its own, wrapped at
    spaces like a header line (this console does not wrap, so rich would let a title
    longer than the screen run on, and the terminal break it inside a word); a Table
    too wide for the screen is printed in column blocks (:func:`_table_blocks`)."""
    from rich.console import Group
    from rich.table import Table

    if isinstance(renderable, Group):
        for part in renderable.renderables:
            _print_renderable(console, part)
        return
    if not isinstance(renderable, Table):
        console.print(renderable)
        return
    title = renderable.title if isinstance(renderable.title, str) else ""
    renderable.title = None
    for part_title, table in _table_blocks(renderable, title, console.width):
        if part_title:
            _print_line(console, f"[italic]{part_title}[/italic]")
        console.print(table)


def _table_blocks(table, title: str, width: int) -> list[tuple[str, object]]:
    """``[(title, Table)]``: ``table`` itself when its columns fit ``width`` without
    cutting a word, else its column blocks (:func:`column_blocks`), the first column (the
    row labels) repeated in each and each title naming the columns it holds.

    rich wraps a cell only between words, and cuts a word that does not fit to "…", which
    would lose digits or a joint name: the narrowest a column can be is its longest word
    (its longest cell when ``no_wrap``)."""
    from rich.cells import cell_len
    from rich.markup import escape
    from rich.table import Table
    from rich.text import Text

    def plain(x) -> str:
        return Text.from_markup(x).plain if isinstance(x, str) else x.plain if isinstance(x, Text) else str(x)

    columns = table.columns
    cells = [list(col.cells) for col in columns]

    def narrowest(k: int) -> int:
        texts = [plain(columns[k].header)] + [plain(c) for c in cells[k]]
        pieces = texts if columns[k].no_wrap else [w for t in texts for w in t.split()]
        return max(map(cell_len, pieces), default=0)

    widths = [narrowest(k) for k in range(len(columns))]
    fixed = 1 + widths[0] + BOX if columns else 0
    if len(columns) < 3 or fixed + sum(w + BOX for w in widths[1:]) <= width:
        return [(title, table)]
    names = [escape(plain(col.header)) for col in columns[1:]]
    out: list[tuple[str, object]] = []
    for a, b in column_blocks(widths[1:], fixed, width):
        part = Table(box=table.box, show_header=table.show_header, show_lines=table.show_lines)
        chosen = [0] + list(range(1 + a, 1 + b))
        for k in chosen:
            col = columns[k]
            part.add_column(col.header, justify=col.justify, no_wrap=col.no_wrap, style=col.style,
                            header_style=col.header_style, overflow=col.overflow)
        for r in range(table.row_count):
            part.add_row(*(cells[k][r] for k in chosen))
        out.append((block_title(title, names, a, b), part))
    return out


def block_title(title: str, names: list[str], a: int, b: int) -> str:
    """``title, columns q1–q4 (of 7)``: the title of the column block ``names[a:b]``."""
    span = f"column {names[a]}" if b - a == 1 else f"columns {names[a]}–{names[b - 1]}"
    return f"{title}, {span} (of {len(names)})" if title else f"{span[0].upper()}{span[1:]} (of {len(names)})"


def _needs_blocks(writer):
    def checked(report: Report, out, precision: int, **options) -> None:
        if not report.blocks:
            raise _no_matrix()
        writer(report, out, precision, **options)

    return checked


def _no_matrix():
    from .errors import InputError

    return InputError("this command has no matrix to write as csv or latex; use --format table or json")


write_csv, write_latex = _needs_blocks(write_csv), _needs_blocks(write_latex)

WRITERS = {"table": write_table, "json": write_json, "csv": write_csv, "latex": write_latex, "yaml": write_yaml}


def write(report: Report, fmt: str, precision: int = 6, out=None) -> None:
    """Write ``report`` in ``fmt`` (one of :data:`FORMATS`) to ``out`` (stdout)."""
    WRITERS[fmt](report, out or sys.stdout, precision)
