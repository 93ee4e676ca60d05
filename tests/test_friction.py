"""What new users trip over on the command line: several -p in one, a spreadsheet's CSV
(byte-order mark, ';'), a typo'd robot name, and the robot and --batch both on stdin."""

from __future__ import annotations

import json
import math

import numpy as np
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from jaccli import robots
from jaccli.cli import main
from jaccli.commands.options import parse_params



def run(*args, input=None):
    return CliRunner().invoke(main, [str(a) for a in args], input=input, catch_exceptions=False)


FEW = settings(max_examples=30, derandomize=True, deadline=None)
names = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,6}", fullmatch=True)
values = st.one_of(st.floats(-1e3, 1e3, allow_nan=False).map(repr), st.sampled_from(
    ["pi/4", "atan2(1, 2)", "2*(1 + 3)", "-0.5", "sqrt(2) / 2", "1e-3"]))


@FEW
@given(st.dictionaries(names, values, min_size=1, max_size=5))
def test_a_comma_separated_p_is_repeated_p(params):
    """-p A=1,B=atan2(1, 2) is -p A=1 -p B=atan2(1, 2): a comma before NAME= splits."""
    items = [f"{k}={v}" for k, v in params.items()]
    assert parse_params([",".join(items)]) == parse_params(items) == params
    assert parse_params([", ".join(items[:2])] + items[2:]) == params


def test_p_lists_give_the_closed_form():
    q1, q2, L1, L2 = 0.3, -1.1, 0.7, 0.3
    res = run("fk", "planar-2r", "-q", f"{q1},{q2}", "-p", f"L1={L1},L2={L2}", "--json")
    assert res.exit_code == 0, res.stderr
    T = np.array(json.loads(res.stdout)["T"])
    assert np.allclose(T[:2, 3], [L1 * math.cos(q1) + L2 * math.cos(q1 + q2),
                                  L1 * math.sin(q1) + L2 * math.sin(q1 + q2)], atol=1e-15)
    res = run("fk", "planar-2r", "-q", "0,0", "-p", "L1=0.7,L1=0.3")
    assert res.exit_code == 2 and "given twice" in res.stderr


rows = st.lists(st.tuples(st.floats(-3, 3, allow_nan=False), st.floats(-3, 3, allow_nan=False)),
                min_size=1, max_size=5)


@FEW
@given(rows, st.booleans(), st.sampled_from(["\n", "\r\n"]))
def test_a_csv_with_a_byte_order_mark_reads_as_without(Q, header, eol):
    text = eol.join((["q1,q2"] if header else []) + [f"{a!r},{b!r}" for a, b in Q]) + eol
    plain = run("fk", "planar-2r", "--batch", "-", "--format", "csv", input=text.encode())
    marked = run("fk", "planar-2r", "--batch", "-", "--format", "csv", input=b"\xef\xbb\xbf" + text.encode())
    assert plain.exit_code == marked.exit_code == 0, marked.stderr
    assert marked.stdout == plain.stdout and marked.stderr == ""


@FEW
@given(rows, st.sampled_from([";", "; ", " ; "]))
def test_semicolon_separated_values_are_named_in_the_error(Q, sep):
    text = "\n".join(f"{a!r}{sep}{b!r}" for a, b in Q) + "\n"
    res = run("fk", "planar-2r", "--batch", "-", input=text)
    assert res.exit_code == 2 and res.stdout == ""
    (line,) = res.stderr.splitlines()
    assert line.startswith("Error: line 1: ") and "';' does not separate values" in line


def _distance(a: str, b: str) -> int:
    """Levenshtein distance."""
    row = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        prev, row[0] = row[0], i
        for j, cb in enumerate(b, 1):
            prev, row[j] = row[j], min(row[j] + 1, row[j - 1] + 1, prev + (ca != cb))
    return row[-1]


@st.composite
def typos(draw):
    """A built-in name with one letter dropped, doubled, swapped with the next or replaced."""
    name = draw(st.sampled_from(robots.names()))
    k = draw(st.integers(0, len(name) - 1))
    kind = draw(st.sampled_from(["drop", "double", "swap", "replace", "upper"]))
    letter = draw(st.sampled_from("abcdefghijklmnopqrstuvwxyz"))
    typo = {"drop": name[:k] + name[k + 1:], "double": name[:k] + name[k] + name[k:],
            "swap": name[:k] + name[k + 1:k + 2] + name[k] + name[k + 2:],
            "replace": name[:k] + letter + name[k + 1:], "upper": name.upper()}[kind]
    return typo


@settings(max_examples=40, derandomize=True, deadline=None)
@given(typos())
def test_a_typod_robot_name_gets_a_did_you_mean(typo):
    if typo.lower() in robots.names() or not typo or "." in typo or "/" in typo:
        return
    res = run("fk", typo, "-q", "0")
    assert res.exit_code == 2
    (line,) = res.stderr.splitlines()
    assert line.startswith(f"Error: {typo}: no such file or built-in robot; did you mean ")
    suggested = line.split("did you mean ", 1)[1].split("?", 1)[0]
    assert suggested in robots.names() and _distance(typo.lower(), suggested) <= 2


def test_a_name_like_no_robot_gets_no_guess():
    res = run("fk", "nosuchrobot", "-q", "0")
    assert res.exit_code == 2 and "did you mean" not in res.stderr


def test_robot_and_batch_both_on_stdin_is_one_error():
    text = robots.path("scara").read_text()  # cat examples/scara.yaml | jaccli fk - --batch -
    for command in (["fk", "-", "--batch", "-"], ["jacobian", "-", "--batch", "-"], ["ik", "-", "--batch", "-"]):
        res = run(*command, input=text)
        assert res.exit_code == 2 and res.stdout == "", command
        (line,) = res.stderr.splitlines()
        assert line.startswith("Error: '-' twice: standard input is the robot file") and "as a file" in line
    res = run("fk", "scara", "--batch", "-", input="0,0,0,0\n")  # one of them on stdin: fine
    assert res.exit_code == 0 and len(res.stdout.splitlines()) == 1
    res = run("fk", "-", "-q", "0,0,0,0", input=robots.path("scara").read_text())
    assert res.exit_code == 0
