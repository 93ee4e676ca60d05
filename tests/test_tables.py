"""Tables on a terminal of 80 or 60 columns: every line fits, no number, joint name or
symbol is split, and a matrix too wide is printed in labelled column blocks that hold
every entry once, in order."""

import json
import re

import numpy as np
import pytest
from rich.cells import cell_len

from jaccli.commands.tables import column_blocks, wrap_expression, wrap_line
from jaccli.output import fmt_number

ROBOT_12 = "\n".join(["name: Twelve links with long joint names", "joints:"] + [
    f"  - {{name: a_rather_long_joint_name_{k:02d}, a: 0.{k + 1}, alpha: {90 if k % 2 else -90}, d: 0.05,"
    f" mass: 1.5, com: [0.01, 0, 0.02]}}" for k in range(12)]) + "\n"


@pytest.fixture
def robot12(tmp_path):
    path = tmp_path / "twelve.yaml"
    path.write_text(ROBOT_12)
    return str(path)


def tables(text: str) -> list[dict]:
    """Parse rich tables out of ``text``: [{title, cols, rows: {label: [cells]}}]."""
    out, title, current = [], [], None
    for line in text.splitlines():
        if line.startswith("┏"):
            current = {"title": " ".join(title[-3:]), "cols": [], "rows": {}}
            out.append(current)
            title = []
        elif line.startswith("┃") and current is not None:
            current["cols"] += [c.strip() for c in line.strip("┃").split("┃")][1:]
        elif line.startswith("│") and current is not None:
            label, *cells = [c.strip() for c in line.strip("│").split("│")]
            current["rows"].setdefault(label, []).extend(cells)
        elif line.startswith("└"):
            current = None
        elif not line.startswith(("┡", "┗")):
            title.append(line)
    return out


def joined(found: list[dict]) -> tuple[list[str], dict]:
    """The columns and rows of column blocks put back side by side."""
    cols, rows = [], {}
    for t in found:
        cols += t["cols"]
        for label, cells in t["rows"].items():
            rows.setdefault(label, []).extend(cells)
    return cols, rows


CASES = [
    ("planar-2r", "30,45", ["jacobian"]),
    ("puma560", "0,45,-45,0,30,0", ["jacobian"]),
    ("panda", "0,-45,0,-135,0,90,45", ["jacobian"]),
    ("tests/data/urdf/panda.urdf", "0,-45,0,-135,0,90,45", ["jacobian", "--tip", "panda_hand_tcp"]),
]


@pytest.mark.parametrize("width", [80, 60])
@pytest.mark.parametrize("robot, q, cmd", CASES)
def test_jacobian_fits_and_keeps_every_number_whole(run, monkeypatch, width, robot, q, cmd):
    args = [cmd[0], robot, "-q", q, "--deg", *cmd[1:]]
    J = np.array(json.loads(run(*args, "--json").stdout)["J"])
    monkeypatch.setenv("COLUMNS", str(width))
    res = run(*args)
    assert res.exit_code == 0, res.stderr
    assert max(cell_len(line) for line in res.stdout.splitlines()) <= width
    found = tables(res.stdout)
    cols, rows = joined(found)
    joints = json.loads(run(*args, "--json").stdout)["joints"]
    assert cols == joints  # every joint name whole, each once, in order
    assert [[fmt_number(v, 6) for v in row] for row in J] == [rows[r] for r in ("vx", "vy", "vz", "wx", "wy", "wz")]
    if len(found) > 1:  # labelled blocks
        assert all(f"{t['cols'][0]}–{t['cols'][-1]}" in t["title"] or f"column {t['cols'][0]}" in t["title"]
                   for t in found)


@pytest.mark.parametrize("width", [80, 60])
def test_twelve_joints_long_names(run, monkeypatch, robot12, width):
    q = ",".join(str(10 * k - 55) for k in range(12))
    data = json.loads(run("statics", robot12, "-q", q, "--deg", "--wrench", "1,-2,3,0.1,0.2,-0.3",
                          "--gravity", "--method", "both", "--json").stdout)
    monkeypatch.setenv("COLUMNS", str(width))
    for args in (["jacobian", robot12, "-q", q, "--deg"], ["fk", robot12, "-q", q, "--deg", "--all"],
                 ["statics", robot12, "-q", q, "--deg", "--wrench", "1,-2,3,0.1,0.2,-0.3", "--gravity",
                  "--method", "both"],
                 ["singularities", robot12, "-q", q, "--deg"]):
        res = run(*args)
        assert res.exit_code == 0, res.stderr
        lines = res.stdout.splitlines()
        assert max(cell_len(line) for line in lines) <= width, args
        for name in data["joints"]:  # joint names are never broken
            assert name in res.stdout
    cols, rows = joined([t for t in tables(res.stdout) if "Singular values" in t["title"]])
    assert len(cols) == 6
    res = run("statics", robot12, "-q", q, "--deg", "--wrench", "1,-2,3,0.1,0.2,-0.3", "--gravity",
              "--method", "both")
    tau = [t for t in tables(res.stdout) if "tau: joint torques" in t["title"]]
    assert len(tau) >= 2
    cols, rows = joined(tau)
    assert cols == data["joints"]
    assert rows["total"] == [fmt_number(v, 6) for v in data["tau"]]
    assert rows["gravity"] == [fmt_number(v, 6) for v in data["tau_gravity"]]


def test_without_columns_a_pipe_keeps_the_natural_width(run):
    res = run("jacobian", "panda", "-q", "0,-45,0,-135,0,90,45", "--deg")
    assert len(tables(res.stdout)) == 1 and max(map(cell_len, res.stdout.splitlines())) > 80


@pytest.mark.parametrize("width", [80, 60])
def test_symbolic_jacobian_never_splits_a_symbol(run, monkeypatch, width):
    pytest.importorskip("sympy")
    wide = run("jacobian", "puma560", "--symbolic", "--short").stdout
    monkeypatch.setenv("COLUMNS", str(width))
    res = run("jacobian", "puma560", "--symbolic", "--short")
    assert max(cell_len(line) for line in res.stdout.splitlines()) <= width
    cols, rows = joined(tables(res.stdout))
    _, rows_wide = joined(tables(wide))
    assert cols == [f"q{k}" for k in range(1, 7)]

    def tokens(rows):
        return {t for cells in rows.values() for c in cells for t in re.findall(r"[\w.*]+", c)}

    assert tokens(rows) == tokens(rows_wide)  # c23*s1 never becomes c2 / 3*s1
    if width == 60:
        assert "" in rows  # the longest closed forms go onto a second line, between terms
        assert all(not c.endswith(("+", "-", "*")) for cells in rows.values() for c in cells)


@pytest.mark.parametrize("width", [80, 60])
def test_robots_fit_columns_in_a_pipe(run, monkeypatch, width):
    monkeypatch.setenv("COLUMNS", str(width))
    res = run("robots")
    assert res.exit_code == 0
    assert max(cell_len(line) for line in res.stdout.splitlines()) <= width
    assert "puma560" in res.stdout and "RRRRRRR" in res.stdout


def test_header_wraps_between_joints(run, monkeypatch):
    monkeypatch.setenv("COLUMNS", "80")
    out = run("jacobian", "panda", "-q", "0,-45,0,-135,0,90,45", "--deg").stdout.splitlines()
    assert out[0].endswith("q3 = 0 rad (0°),") and out[1].startswith("q4 = -2.35619 rad (-135°)")


def test_column_blocks_are_even_and_fit():
    assert column_blocks([9] * 7, 6, 80) == [(0, 4), (4, 7)]
    assert column_blocks([9] * 7, 6, 200) == [(0, 7)]
    for widths in ([3, 40, 3, 3, 30, 9], [12] * 12, [70, 1]):
        for width in (60, 80):
            blocks = column_blocks(widths, 6, width)
            assert [c for a, b in blocks for c in range(a, b)] == list(range(len(widths)))
            for a, b in blocks:
                assert b - a == 1 or 6 + sum(w + 3 for w in widths[a:b]) <= width


def test_wrapping_keeps_words_and_terms():
    text = "q1 = 0.523599 rad (30°), q2 = -0.785398 rad (-45°), q3 = 1 rad (57.2958°)"
    for width in range(20, 80):
        lines = wrap_line(text, width)
        assert " ".join(lines) == text and all(len(x) <= width for x in lines)
    expr = "0.15005*c1 - 0.4318*c2*s1 - 0.0203*c23*s1 + 0.4318*s1*s23"
    lines = wrap_expression(expr, 31).split("\n")
    assert lines == ["0.15005*c1 - 0.4318*c2*s1", "- 0.0203*c23*s1 + 0.4318*s1*s23"]


def test_every_help_fits_80_columns():
    """--help of the group and of every command, on an 80-column terminal."""
    from click.testing import CliRunner

    from jaccli.cli import main

    for name in [None, *sorted(main.commands)]:
        res = CliRunner().invoke(main, [name, "--help"] if name else ["--help"], terminal_width=80)
        assert res.exit_code == 0
        too_long = [line for line in res.output.splitlines() if len(line) > 80]
        assert not too_long, (name, too_long)


@pytest.mark.parametrize("width", [80, 60])
def test_a_table_title_wraps_at_spaces(run, monkeypatch, robot12, width):
    """A table's title longer than the screen (info's "Link masses (for --gravity): …")
    wraps between words like a header line; rich, on a console that does not wrap, let it
    run on and an 80-column terminal broke it inside a word ("li" / "nk frame")."""
    title = "Link masses (for --gravity): the link each joint moves, centre of mass in its link frame"
    monkeypatch.setenv("COLUMNS", str(width))
    for robot in ("puma560", robot12):
        res = run("info", robot)
        assert res.exit_code == 0, res.stderr
        lines = res.stdout.splitlines()
        assert max(cell_len(line) for line in lines if robot12 not in line) <= width  # (a path stays whole)
        top = next(k for k, line in enumerate(lines) if line.startswith("Link masses"))
        end = next(k for k in range(top, len(lines)) if lines[k].startswith("┏"))
        assert " ".join(lines[top:end]) == title and end - top == 2


def _info_cases(robot12):
    return [["info", "puma560"], ["info", robot12], ["info", "tests/data/urdf/ur5.urdf", "--tip", "tool0"],
            ["info", "tests/data/urdf/panda.urdf", "--tip", "panda_hand_tcp"]]


@pytest.mark.parametrize("width", [80, 60])
def test_info_tables_too_wide_come_in_column_blocks(run, monkeypatch, robot12, width):
    """info's tables (DH table, URDF chain, masses) on a narrow terminal: rich used to cut
    a joint name or a number that did not fit to "…" (`a_rather_long…`, `0.67…`) and to
    wrap a vector or a range inside its cell (`0 0` / `0.089159`). Now no cell is cut or
    wrapped: a table too wide comes in column blocks, the joint column repeated, which put
    side by side give the wide table back, cell for cell."""
    for args in _info_cases(robot12):
        monkeypatch.delenv("COLUMNS", raising=False)
        wide = run(*args).stdout  # a pipe: the natural width
        monkeypatch.setenv("COLUMNS", str(width))
        res = run(*args)
        assert res.exit_code == 0, res.stderr
        lines = res.stdout.splitlines()
        assert max(cell_len(line) for line in lines if robot12 not in line) <= width, args  # (a path stays whole)
        assert "…" not in res.stdout
        cols, rows = joined(tables(res.stdout))
        assert (cols, rows) == joined(tables(wide)), args
        assert all(len(cells) == len(rows[next(iter(rows))]) for cells in rows.values())  # one line per row


@pytest.mark.parametrize("width", [80, 60])
def test_singularity_examples_keep_long_joint_names(run, monkeypatch, width):
    """The table of example configurations of a 7-joint URDF: `panda_j…` headers before."""
    args = ["singularities", "tests/data/urdf/panda.urdf", "--tip", "panda_hand_tcp", "--search",
            "--samples", "200", "--seed", "2"]
    wide = run(*args).stdout
    monkeypatch.setenv("COLUMNS", str(width))
    res = run(*args)
    assert res.exit_code == 0 and max(cell_len(line) for line in res.stdout.splitlines()) <= width
    assert "…" not in res.stdout

    def examples(text):
        return joined([t for t in tables(text) if t["cols"] and t["cols"][0].startswith("panda_joint")])

    cols, rows = examples(res.stdout)
    assert cols == [f"panda_joint{k}" for k in range(1, 8)] and rows and (cols, rows) == examples(wide)
