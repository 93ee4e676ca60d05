"""Hostile input, generated: each class of input that once gave a traceback, a hang or a
silent wrong answer, tried over many generated members of the class (hypothesis with
``derandomize=True`` and a bounded number of examples, so every run tries the same inputs).

The contract for bad input: exit 2 and exactly one line ``Error: …`` on stderr, no
traceback; in ``--batch`` the good lines before a bad one are still written.
"""

import json
import os
import stat
import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from jaccli.cli import main

FEW = settings(max_examples=25, derandomize=True, deadline=None,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def invoke(*args, input=None):
    return CliRunner().invoke(main, [str(a) for a in args], input=input, catch_exceptions=False)


def assert_one_error_line(res, *says):
    """Exit 2, one ``Error:`` line on stderr (no traceback), containing each of ``says``."""
    lines = res.stderr.splitlines()
    assert res.exit_code == 2, (res.exit_code, res.stdout[-500:], res.stderr[-500:])
    assert len(lines) == 1 and lines[0].startswith("Error: "), res.stderr[-1000:]
    assert "Traceback" not in res.stderr
    for word in says:
        assert word in lines[0], lines[0]
    return lines[0]


# ---------------------------------------------------------------- expression depth

#: Ways to wrap an expression one level deeper; each counts at least one level.
WRAPS = [
    lambda x: f"({x})", lambda x: f"-{x}", lambda x: f"+{x}", lambda x: f"2^{x}",
    lambda x: f"2**{x}", lambda x: f"sin({x})", lambda x: f"atan2({x}, 1)", lambda x: f"abs(-{x})",
    lambda x: f"({x})deg",
]


@st.composite
def deep_expressions(draw, min_depth=101, max_depth=700):
    """An expression nested ``min_depth``..``max_depth`` levels, by a random mix of wraps."""
    depth = draw(st.integers(min_depth, max_depth))
    kinds = draw(st.lists(st.sampled_from(range(len(WRAPS))), min_size=depth, max_size=depth))
    text = draw(st.sampled_from(["0", "1", "q", "pi"])).replace("q", "0.5")
    for k in kinds:
        text = WRAPS[k](text)
    return text


@FEW
@given(deep_expressions())
def test_a_deeply_nested_expression_is_one_error_line_everywhere(text):
    assert_one_error_line(invoke("fk", "planar-2r", "-q", f"{text},0"), "-q", "value 1")
    assert_one_error_line(invoke("fk", "planar-2r", "-p", f"L1={text}", "-q", "0,0"), "-p")
    assert_one_error_line(invoke("statics", "planar-2r", "-q", "0,0", "--wrench", f"0,{text},0,0,0,0"),
                          "--wrench", "value 2")
    assert_one_error_line(invoke("euler-zyz", "--matrix", f"1,0,0,0,1,0,0,0,{text}"), "--matrix", "value 9")


@FEW
@given(deep_expressions(), st.integers(0, 5))
def test_a_deep_expression_on_a_batch_line_keeps_the_lines_before_it(text, good):
    lines = ["0.1, 0.2"] * good + [f"{text}, 0"] + ["0, 0"]
    res = invoke("fk", "planar-2r", "--batch", "-", "--json", input="\n".join(lines) + "\n")
    assert_one_error_line(res, f"line {good + 1}")
    assert [json.loads(x)["q"] for x in res.stdout.splitlines()] == [[0.1, 0.2]] * good


@FEW
@given(deep_expressions())
def test_a_deep_expression_in_a_robot_file_names_its_place(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("deep") / "robot.yaml"
    path.write_text(f"joints:\n  - {{a: 1}}\n  - {{a: {json.dumps(text)}}}\n")
    assert_one_error_line(invoke("fk", path, "-q", "0,0"), f"{path}:3", "joints[1].a")


@settings(max_examples=40, derandomize=True, deadline=None)
@given(deep_expressions(min_depth=1, max_depth=40))
def test_expressions_within_the_depth_bound_still_evaluate(text):
    """The bound is on nesting, not on ordinary expressions: 40 levels of any wrap parse."""
    from jaccli.expr import ExprError, evaluate

    try:
        evaluate(text, {}, "rad")
    except ExprError as exc:  # only arithmetic trouble, never the depth bound
        assert "nested" not in str(exc)


# ---------------------------------------------------------------- huge numbers in files

HUGE_INTS = st.one_of(
    st.integers(309, 5000).map(lambda n: "9" * n),                        # above 1.8e308
    st.integers(4301, 6000).map(lambda n: "1" + "0" * (n - 1)),          # beyond int()'s digit limit
    st.integers(309, 400).map(lambda n: "-" + "7" * n),
    st.integers(260, 2000).map(lambda n: "0x" + "f" * n),                # YAML 1.1 hex
)


@FEW
@given(HUGE_INTS, st.sampled_from(["a", "d", "offset", "alpha"]))
def test_a_huge_integer_in_a_robot_file_is_refused_with_its_line(tmp_path_factory, digits, key):
    path = tmp_path_factory.mktemp("huge") / "robot.yaml"
    path.write_text(f"parameters: {{L: 1}}\njoints:\n  - {{a: L}}\n  - {{{key}: {digits}}}\n")
    assert_one_error_line(invoke("fk", path, "-q", "0,0"), f"{path}:4:", "too large")
    path.write_text(f"parameters: {{L: {digits}}}\njoints:\n  - {{a: L}}\n")
    assert_one_error_line(invoke("fk", path, "-q", "0"), f"{path}:1:", "too large")


@FEW
@given(st.one_of(HUGE_INTS.filter(lambda t: not t.startswith("0x")),
                 st.integers(309, 999).map(lambda e: f"1e{e}"), st.integers(309, 999).map(lambda e: f"-2.5E+{e}")),
       st.integers(0, 4), st.booleans())
def test_a_huge_number_on_a_json_batch_line_is_a_bad_line(number, good, as_object):
    bad = f'{{"q1": {number}, "q2": 0}}' if as_object else f"[0, {number}]"
    lines = ["[0.5, 0.25]"] * good + [bad, "[0, 0]"]
    res = invoke("fk", "planar-2r", "--batch", "-", "--json", input="\n".join(lines) + "\n")
    assert_one_error_line(res, f"line {good + 1}", "largest float")
    assert len(res.stdout.splitlines()) == good


@FEW
@given(st.integers(2, 6000), st.sampled_from(["[", '{"q1": ']), st.integers(0, 3))
def test_deep_json_on_a_batch_line_is_a_bad_line(depth, opener, good):
    closer = {"[": "]", '{"q1": ': "}"}[opener]
    bad = opener * depth + "0" + closer * depth
    lines = ["0, 0"] * good + [bad]
    res = invoke("fk", "planar-2r", "--batch", "-", "--json", input="\n".join(lines) + "\n")
    assert_one_error_line(res, f"line {good + 1}")
    assert len(res.stdout.splitlines()) == good


@FEW
@given(st.sampled_from(["NaN", "Infinity", "-Infinity"]))
def test_json_non_finite_constants_are_bad_lines(word):
    assert_one_error_line(invoke("fk", "planar-2r", "--batch", "-", input=f"[{word}, 0]\n"), "line 1", word)


# ---------------------------------------------------------------- duplicate keys

ROBOT_LINES = ["name: two", "convention: standard", "parameters: {L1: 1, L2: 2}",
               "joints:", "  - {name: q1, a: L1}", "  - {name: q2, a: L2}"]


@FEW
@given(st.sampled_from(["name: other", "convention: modified", "parameters: {L1: 3}",
                        "joints:\n  - {a: 9}", "angle_unit: deg"]),
       st.sampled_from([0, 1, 2, 3, len(ROBOT_LINES)]))
def test_a_top_level_key_given_twice_is_refused_naming_both_lines(tmp_path_factory, extra, at):
    key = extra.split(":")[0]
    lines = [x for x in ROBOT_LINES]
    lines.insert(at, extra)
    text = "\n".join(lines) + "\n"
    first = next(i for i, x in enumerate(text.splitlines()) if x.startswith(key + ":")) + 1
    second = [i for i, x in enumerate(text.splitlines()) if x.startswith(key + ":")][-1] + 1
    if first == second:  # the key was not in the file before (angle_unit)
        return
    path = tmp_path_factory.mktemp("dup") / "robot.yaml"
    path.write_text(text)
    for args in (["fk", path, "-q", "0,0"], ["validate", path]):
        res = invoke(*args)
        out = res.stderr + res.stdout
        assert res.exit_code != 0
        assert f"lines {first} and {second}" in out and f"key '{key}'" in out, out


@FEW
@given(st.sampled_from(["a", "name", "type", "offset", "L1"]), st.booleans())
def test_a_nested_key_given_twice_is_refused(tmp_path_factory, key, flow):
    path = tmp_path_factory.mktemp("dup") / "robot.yaml"
    if key == "L1":
        path.write_text("parameters:\n  L1: 1\n  L1: 2\njoints:\n  - {a: L1}\n")
        where = "lines 2 and 3"
    elif flow:
        path.write_text(f"joints:\n  - {{{key}: 0, d: 1, {key}: 0}}\n")
        where = "line 2 column"
    else:
        path.write_text(f"joints:\n  - {key}: 0\n    d: 1\n    {key}: 0\n")
        where = "lines 2 and 4"
    line = assert_one_error_line(invoke("fk", path, "-q", "0"), "given twice", where)
    assert line.startswith(f"Error: {path}:")


# ---------------------------------------------------------------- control characters

@FEW
@given(st.sampled_from(["\0", "\x01", "\x07", "\x1b", "\x7f", "\ufffe"]), st.integers(0, 40))
def test_a_control_character_in_a_robot_file_is_one_error_line(tmp_path_factory, char, at):
    text = "joints:\n  - {a: 1}\n  - {a: 2}\n"
    at = min(at, len(text))
    path = tmp_path_factory.mktemp("ctl") / "robot.yaml"
    path.write_bytes((text[:at] + char + text[at:]).encode("utf-8"))
    res = invoke("fk", path, "-q", "0,0")
    assert_one_error_line(res, str(path))


# ---------------------------------------------------------------- files that are not files

@pytest.mark.parametrize("kind", ["fifo", "device", "directory"])
@pytest.mark.parametrize("how", ["robot", "batch"])
def test_only_regular_files_are_read_and_a_fifo_never_blocks(tmp_path, kind, how):
    if kind == "fifo":
        path = tmp_path / "pipe"
        os.mkfifo(path)  # no writer: a blocking open would wait forever
    else:
        path = "/dev/zero" if kind == "device" else tmp_path
    args = ["fk", path, "-q", "0,0"] if how == "robot" else ["fk", "planar-2r", "--batch", path]
    out = subprocess.run([sys.executable, "-m", "jaccli", *map(str, args)], capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 2 and out.stderr.count("\n") == 1, out.stderr
    assert {"fifo": "named pipe", "device": "a device", "directory": "a directory"}[kind] in out.stderr


@FEW
@given(st.text(st.characters(max_codepoint=0x7f, whitelist_categories=("Cc",)), min_size=1, max_size=5))
def test_control_characters_in_a_name_stay_on_one_line(chars):
    res = invoke("fk", f"robot{chars}.yaml", "-q", "0")
    assert_one_error_line(res)
    assert "\x1b" not in res.stderr
