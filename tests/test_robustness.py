"""Odd input and odd surroundings: closed pipes, empty values, extreme numbers.

Each test here is a fault found by using jaccli as its users do (in shell pipelines, with
typing slips, with robot files of any size) and says what the right behaviour is.
"""

import json
import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest
from conftest import load

EXAMPLES = os.path.join(os.path.dirname(__file__), os.pardir, "examples")


@pytest.mark.parametrize("args", [
    ["info", "puma560"],                                     # a rich table (rich would exit 1)
    ["fk", "puma560", "-q", "0,0,0,0,0,0", "--json"],        # click.echo (click would exit 1)
    ["jacobian", "puma560", "-q", "0,0,0,0,0,0", "--format", "csv"],
    ["fk", "puma560", "--batch", os.path.join(EXAMPLES, "puma560-configs.txt"), "--deg", "--json"],
    ["fk", "--help"],
])
def test_closed_output_pipe_stops_quietly_with_status_0(args):
    """`jaccli … | head -1`: the reader has gone before jaccli writes. No message, exit 0."""
    read_end, write_end = os.pipe()
    os.close(read_end)  # every write to write_end now fails with EPIPE
    try:
        out = subprocess.run([sys.executable, "-m", "jaccli", *args], stdout=write_end,
                             stderr=subprocess.PIPE, text=True, timeout=60)
    finally:
        os.close(write_end)
    assert (out.returncode, out.stderr) == (0, "")


@pytest.mark.parametrize("args, where, k, of", [
    (["fk", "planar-2r", "-q", "1,,2"], "-q", 2, 3),        # was q = (1, 2): the 2 moved to q2
    (["fk", "planar-3r", "-q", "1,,2"], "-q", 2, 3),
    (["fk", "planar-2r", "-q", "0,0,"], "-q", 3, 3),
    (["fk", "planar-2r", "-q", ",0,0"], "-q", 1, 3),
    (["statics", "planar-2r", "-q", "0,0", "--wrench", "1,,0,0,0,0"], "--wrench", 2, 6),
    (["fk", "planar-2r", "--symbolic", "-q", "q1=0,,"], "-q", 2, 3),
])
def test_an_empty_value_is_an_error_not_dropped(run, args, where, k, of):
    res = run(*args)
    assert res.exit_code == 2, res.stdout
    assert res.stderr.startswith(f"Error: {where}: value {k} of {of} is empty")


def test_an_empty_value_in_a_batch_line_is_a_bad_line(run):
    res = run("fk", "planar-2r", "--batch", "-", "--json", "--keep-going", input="0,0\n1,,2\n3 4\n(1),,2\n")
    assert res.exit_code == 1
    assert [json.loads(line)["q"] for line in res.stdout.splitlines()] == [[0, 0], [3, 4]]
    assert "line 2: value 2 of 3 is empty" in res.stderr and "line 4: value 2 of 3 is empty" in res.stderr


def test_blank_q_still_says_how_many_values(run):
    res = run("fk", "planar-2r", "-q", " ")
    assert res.exit_code == 2 and "got 0 values, but Planar 2R needs 2" in res.stderr


def _help_examples():
    """Every `jaccli …` line under "Examples:" in every --help, up to a pipe or redirect."""
    from click.testing import CliRunner

    from jaccli.cli import main

    out = []
    for name in [None, *sorted(main.commands)]:
        text = CliRunner().invoke(main, [name, "--help"] if name else ["--help"]).output
        text = re.sub(r" \\\n\s+", " ", text)  # an example continued on the next line
        assert "Examples:" in text, f"{name or 'jaccli'} --help has no examples"
        for line in text.split("Examples:", 1)[1].splitlines()[1:]:
            if not line.strip():
                break
            out.append(pytest.param(line.strip().split(" | ")[0].split(" > ")[0], id=line.strip()[:70]))
    return out


PLACEHOLDERS = ("hw3.yaml", "my_robot.yaml")  # files the reader has, not the repository


@pytest.mark.parametrize("cmd", _help_examples())
def test_help_examples_run(run, cmd, tmp_path, monkeypatch):
    """The examples are run from the repository (their paths are relative to it); files
    they write (--plot, --csv, draw -o) go to a temporary directory."""
    import glob
    import shlex

    if any(p in cmd for p in PLACEHOLDERS):
        pytest.skip("a file of the reader's")
    root = os.path.abspath(os.path.join(EXAMPLES, os.pardir))
    args = [a if not a.endswith((".png", ".csv", ".svg", ".pdf", ".gif")) else str(tmp_path / a) for a in shlex.split(cmd)[1:]]
    args = [os.path.join(root, a) if os.path.exists(os.path.join(root, a)) else a for a in args]
    args = [p for a in args for p in (sorted(glob.glob(os.path.join(root, a))) if "*" in a else [a])]
    res = run(*args)
    expected = 1 if cmd == "jaccli grade examples/grade/assignment.yaml examples/grade/student.yaml" else 0
    assert res.exit_code == expected, res.stderr


MIMIC_CHAIN = """\
name: mimic
convention: chain
joints:
  - {name: q1, type: revolute, axis: [0, 0, 1], post: {xyz: [1, 0, 0]}}
  - {name: q2, type: revolute, axis: [0, 0, 1], mimic: {joint: q1, multiplier: -2}, post: {xyz: [1, 0, 0]}}
  - {name: d3, type: prismatic, axis: [1, 0, 0]}
"""


@pytest.mark.parametrize("command", ["fk", "jacobian", "singularities", "statics"])
def test_symbolic_refuses_chain_form(run, command):
    """--symbolic builds DH rows; a chain-form file read as DH gave p = 0 for the exported
    2-link arm (L1 cos q1 + L2 cos(q1 + q2) numerically), and an IndexError with a mimic joint."""
    pytest.importorskip("sympy")
    exported = run("export", "planar-2r").stdout
    for text in (exported, MIMIC_CHAIN):
        res = run(command, "-", "--symbolic", input=text)
        assert res.exit_code == 2, res.stdout
        assert res.stderr == ("Error: <stdin>: --symbolic reads DH robot files (convention standard or "
                              "modified), not chain form\n")


PANDA_Q = [0.1, -0.5, 0.2, -2.0, 0.3, 1.5, 0.7]


def test_table_to_a_pipe_keeps_every_digit(run):
    """A 7-column J written to a file or pipe was cut to 80 columns: -0.1871… for -0.187100."""
    from jaccli.kinematics import jacobian

    res = run("jacobian", "panda", "-q", ",".join(map(str, PANDA_Q)))
    assert res.exit_code == 0 and "…" not in res.stdout
    J = jacobian(load("panda"), np.array(PANDA_Q), "base")
    rows = [line for line in res.stdout.splitlines() if line.startswith("│")]
    for line, row in zip(rows, J):
        cells = [c.strip() for c in line.strip("│").split("│")[1:]]
        assert cells == [f"{v:.6f}".replace("-0.000000", "0.000000") for v in row]


def test_table_on_a_narrow_terminal_splits_columns_instead_of_cutting_numbers(monkeypatch):
    import io

    from jaccli.kinematics import jacobian
    from jaccli.output import TWIST_ROWS, Block, Report, write

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setenv("COLUMNS", "60")
    monkeypatch.setenv("NO_COLOR", "1")
    J = jacobian(load("panda"), np.array(PANDA_Q), "base")
    out = Terminal()
    write(Report({}, [Block("J", "J", J, TWIST_ROWS, [f"q{i}" for i in range(1, 8)])]), "table", 6, out)
    import re

    text = re.sub(r"\x1b\[[0-9;]*m", "", out.getvalue())  # bold labels on a terminal
    assert max(map(len, text.splitlines())) <= 60 and "…" not in text
    cells = [c.strip() for line in text.splitlines() if line.startswith("│") for c in line.split("│")[2:-1]]
    assert sorted(cells) == sorted(f"{v:.6f}".replace("-0.000000", "0.000000") for v in J.ravel())


def test_latex_writes_infinity_as_latex(run):
    """The condition number at a singularity is infinite: \\infty, not the word inf."""
    res = run("singularities", "planar-2r", "-q", "30,0", "--deg", "--rows", "vx,vy", "--format", "latex")
    assert res.exit_code == 0
    assert "\\kappa &= \\infty \\\\\n" in res.stdout and "inf \\\\" not in res.stdout.replace("\\infty", "")


@pytest.mark.parametrize("args", [["fk", "-", "-q", "0"], ["fk", "planar-2r", "--batch", "-"], ["euler-zyz", "-"],
                                  ["grade", "-"]])
def test_closed_stdin_is_an_error_not_a_traceback(args):
    """`jaccli fk - <&-`: Python has no sys.stdin at all (None)."""
    out = subprocess.run([sys.executable, "-m", "jaccli", *args], capture_output=False, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, timeout=60, preexec_fn=lambda: os.close(0))
    assert (out.returncode, out.stderr) == (2, "Error: '-' reads standard input, but standard input is closed\n")


@pytest.mark.parametrize("args", [["fk", "-", "-q", "0"], ["euler-zyz", "-"], ["grade", "-"]])
def test_stdin_that_is_not_utf8_is_an_error_not_a_traceback(run, args):
    res = run(*args, input=b"\xff\xfe")
    assert (res.exit_code, res.stderr) == (2, "Error: <stdin>: not a text file (byte 1 is not UTF-8)\n")


@pytest.mark.parametrize("q, message", [
    ("(,0", "-q: a parenthesis is not closed in '(,0'"),  # was "got 1 value": the comma hid in it
    ("(1,0", "-q: a parenthesis is not closed in '(1,0'"),
    ("sin(1)),0", "-q: value 1 (q1) 'sin(1))': unexpected ')' at position 7"),  # was "got 1 value"
    ("1),(0", "-q: value 1 (q1) '1)': unexpected ')' at position 2"),
])
def test_unbalanced_parentheses_are_named(run, q, message):
    res = run("fk", "planar-2r", "-q", q)
    assert (res.exit_code, res.stderr) == (2, f"Error: {message}\n")


def test_balanced_parentheses_still_split_outside_them(run):
    res = run("fk", "planar-2r", "-q", "atan2(1,2),((0))", "--json")
    assert res.exit_code == 0 and json.loads(res.stdout)["q"] == [math.atan2(1, 2), 0.0]


def test_a_linear_algebra_breakdown_is_bad_input_not_a_traceback(run, monkeypatch):
    """Values near 1e300 can make numpy's SVD fail to converge; that is reported as input."""
    import numpy as np

    import jaccli.kinematics

    def broken(*args, **kwargs):
        raise np.linalg.LinAlgError("SVD did not converge")

    monkeypatch.setattr(jaccli.kinematics, "jacobian_from_pose", broken)
    res = run("jacobian", "planar-2r", "-q", "0,0")
    assert res.exit_code == 2
    assert res.stderr.startswith("Error: the computation broke down (SVD did not converge)")


def test_overflow_is_one_error_line_naming_the_inputs(run):
    """Lengths near the largest double overflow: x = L1 + L2 = 2e308 is no double, so T
    has no answer (JSON null would be a silent wrong one): one error, not numpy's noise."""
    res = run("fk", "planar-2r", "-q", "0,0", "-p", "L1=1e308", "-p", "L2=1e308", "--json")
    assert res.exit_code == 2 and res.stdout == ""
    assert res.stderr.splitlines() == [
        "Error: T is not finite (inf or nan): the arithmetic overflows with these inputs (-q, -p); "
        "give values of a sensible size"]
    res = run("fk", "planar-2r", "-q", "0,0", "--json")
    assert res.stderr == ""
