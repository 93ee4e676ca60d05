"""Hostile input, generated: each class of input that once gave a traceback, a hang or a
silent wrong answer, tried over many generated members of the class (hypothesis with
``derandomize=True`` and a bounded number of examples, so every run tries the same inputs).

The contract for bad input: exit 2 and exactly one line ``Error: …`` on stderr, no
traceback; in ``--batch`` the good lines before a bad one are still written.
"""

import json
import os
import subprocess
import sys

import click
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


# ---------------------------------------------------------------- grade: one bad answer, one question

ASSIGNMENT = {"questions": [
    {"id": "T", "robot": "planar-2r", "q": [0, 0], "quantity": "fk"},
    {"id": "s", "robot": "planar-2r", "quantity": "singularities", "rows": "vx,vy"},
    {"id": "d", "robot": "planar-2r", "quantity": "det", "rows": "vx,vy"},
]}
GOOD = {"T": [[1, 0, 0, 2], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "s": ["q2 = 0", "q2 = pi"],
        "d": "L1*L2*sin(q2)"}

HOSTILE_ANSWERS = st.one_of(
    deep_expressions(),                                                     # 2^2^2… and friends
    st.integers(2, 40).map(lambda k: "[" * k + "1" + "]" * k),             # as YAML flow lists
    st.integers(11, 60).map(lambda k: json.loads("[" * k + "1" + "]" * k)),
    st.just(None),                                                          # blank: missing
    st.sampled_from([{"x": 1}, True, "q2 >= 0", "1/0", "q9", "q2 = = 0", "sin(", "2^2^2^2^2^2"]),
)


@FEW
@given(st.sampled_from(["T", "s", "d"]), HOSTILE_ANSWERS)
def test_one_hostile_answer_spoils_only_its_question(tmp_path_factory, qid, answer):
    folder = tmp_path_factory.mktemp("grade")
    hw = folder / "hw.json"
    hw.write_text(json.dumps(ASSIGNMENT))
    bad = folder / "bad.json"
    bad.write_text(json.dumps({"answers": {**GOOD, qid: answer}}))
    good = folder / "good.json"
    good.write_text(json.dumps({"answers": GOOD}))
    res = invoke("grade", hw, bad, good, "--json")
    assert res.exit_code == 1, res.stderr
    subs = json.loads(res.stdout)["submissions"]
    assert [s["status"] for s in subs] == ["graded", "graded"]
    verdicts = [{c["id"]: c["verdict"] for c in s["questions"]} for s in subs]
    assert verdicts[1] == {"T": "correct", "s": "correct", "d": "correct"}
    others = {k: v for k, v in verdicts[0].items() if k != qid}
    assert set(others.values()) == {"correct"}
    assert verdicts[0][qid] in (("missing",) if answer is None else ("invalid", "wrong"))


@settings(max_examples=12, derandomize=True, deadline=None)
@given(st.sampled_from(["abs(sin(q2)) = 0", "sin(q2)^2 = 0", "-3*abs(sin(q2)) = 0", "abs(L1*L2*sin(q2)) = 0",
                        "sin(q2)^4 = 0", "abs(sin(q2)) + sin(q2)^2 = 0"]))
def test_a_singularity_condition_that_touches_zero_is_right(tmp_path_factory, answer):
    """|f| = 0 and f^2 = 0 have the same zeros as f = 0, though they do not change sign."""
    folder = tmp_path_factory.mktemp("grade")
    hw = folder / "hw.json"
    hw.write_text(json.dumps({**ASSIGNMENT, "answers": {**GOOD, "s": answer}}))
    res = invoke("grade", hw, "--json")
    checks = json.loads(res.stdout)["submissions"][0]["questions"]
    assert {c["id"]: c["verdict"] for c in checks}["s"] == "correct", checks


@FEW
@given(st.sampled_from(["../robot.yaml", "../../etc/passwd", "/etc/shadow", "sub/../../robot.yaml",
                        "link.yaml"]))
def test_an_assignment_robot_outside_its_folder_needs_allow_paths(tmp_path_factory, robot):
    root = tmp_path_factory.mktemp("paths")
    folder = root / "hw"
    folder.mkdir()
    (root / "robot.yaml").write_text("joints:\n  - {a: 1}\n  - {a: 1}\n")
    if not (folder / "link.yaml").exists():
        (folder / "link.yaml").symlink_to(root / "robot.yaml")  # a link out of the folder
    hw = folder / "hw.json"
    hw.write_text(json.dumps({"questions": [{"id": "T", "robot": robot, "q": [0, 0], "quantity": "fk"}],
                              "answers": {"T": GOOD["T"]}}))
    assert_one_error_line(invoke("grade", hw), "outside the assignment's folder", "--allow-paths")
    if robot in ("../robot.yaml", "link.yaml", "sub/../../robot.yaml"):
        res = invoke("grade", hw, "--allow-paths")
        assert res.exit_code == 0, res.stderr


def test_an_assignment_robot_is_read_relative_to_the_assignment_and_a_fifo_never_blocks(tmp_path):
    (tmp_path / "arm.yaml").write_text("joints:\n  - {a: 1}\n  - {a: 1}\n")
    os.mkfifo(tmp_path / "pipe.yaml")
    hw = tmp_path / "hw.json"
    hw.write_text(json.dumps({"questions": [{"id": "T", "robot": "arm.yaml", "q": [0, 0], "quantity": "fk"}],
                              "answers": {"T": GOOD["T"]}}))
    out = subprocess.run([sys.executable, "-m", "jaccli", "grade", str(hw)], capture_output=True, text=True,
                         timeout=60, cwd="/")
    assert out.returncode == 0, out.stderr
    hw.write_text(json.dumps({"questions": [{"id": "T", "robot": "pipe.yaml", "q": [0, 0], "quantity": "fk"}]}))
    out = subprocess.run([sys.executable, "-m", "jaccli", "grade", str(hw)], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 2 and "named pipe" in out.stderr


@FEW
@given(st.sampled_from([".nan", ".inf", "-.inf", "1e3", "2E-1"]), st.sampled_from(["points", "rtol", "atol"]))
def test_question_numbers_are_finite_and_yaml11_exponents_are_explained(tmp_path_factory, text, key):
    path = tmp_path_factory.mktemp("grade") / "hw.yaml"
    path.write_text(f"questions:\n  - {{id: T, robot: planar-2r, q: [0, 0], quantity: fk, {key}: {text}}}\n"
                    "answers: {T: 0}\n")
    res = invoke("grade", path)
    if key != "points" and "e" in text.lower() and "." not in text:  # tolerances are expressions
        assert res.exit_code in (0, 1), res.stderr
        return
    line = assert_one_error_line(res, "questions[0]")
    if "e" in text.lower() and "." not in text:
        assert "write" in line and ".0e" in line.lower()


@pytest.mark.parametrize("args, option", [
    (["grade", "examples/grade/assignment.yaml", "--rtol", "nan"], "--rtol"),
    (["grade", "examples/grade/assignment.yaml", "--atol", "inf"], "--atol"),
    (["grade", "examples/grade/assignment.yaml", "--seed", "-1"], "--seed"),
    (["singularities", "planar-2r", "--search", "--seed", "-5"], "--seed"),
])
def test_grade_and_search_options_blame_the_option(args, option):
    res = invoke(*args)
    assert res.exit_code == 2 and f"'{option}'" in res.stderr, res.stderr


# ---------------------------------------------------------------- big files: counted before the work

@settings(max_examples=6, derandomize=True, deadline=None)
@given(st.integers(1001, 40000), st.sampled_from(["  - {{a: 1, d: 0}}", "  - a: 1\n    d: 0", "  - {{a: {k}}}"]))
def test_too_many_entries_are_refused_at_the_first_one_too_many(tmp_path_factory, count, row):
    path = tmp_path_factory.mktemp("big") / "robot.yaml"
    lines = "\n".join(row.format(k=k) for k in range(count))
    path.write_text("joints:\n" + lines + "\n")
    if path.stat().st_size > (1 << 20):
        return  # the size cap refuses it first
    per = row.count("\n") + 1
    line = assert_one_error_line(invoke("fk", path, "-q", "0"), "more than 1000 entries")
    assert f"{path}:{2 + 1000 * per}:" in line  # the 1001st entry's line


# ---------------------------------------------------------------- deep YAML: refused before the parsers work

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
_CLOSE = {"[": "]", "{": "}", "{a: ": "}"}


@st.composite
def nested_yaml(draw, min_depth, max_depth, flows=("[", "{", "{a: ")):
    """``(text, depth)``: YAML lists and mappings ``depth`` deep. Block collections outside
    (one ``-`` or ``a:`` per line, one space deeper each, or compact ``- - -``), flow ones
    inside (a repeated pattern of ``flows``), closed or, when ``open`` is drawn, not."""
    depth = draw(st.integers(min_depth, max_depth))
    compact = draw(st.booleans())
    block = draw(st.integers(0, depth if compact else min(depth, 300)))  # 300 indented lines: 45 KB
    if compact:
        head = "- " * block
    else:
        kinds = draw(st.lists(st.sampled_from(["-", "a:"]), min_size=1, max_size=4)) * block
        head = "".join(f"{' ' * i}{k}\n" for i, k in enumerate(kinds[:block])) + " " * block
    opens = (draw(st.lists(st.sampled_from(flows), min_size=1, max_size=4)) * depth)[:depth - block]
    tail = "" if draw(st.booleans()) and depth > 100 else "".join(_CLOSE[o] for o in reversed(opens))
    return head + "".join(opens) + "1" + tail + "\n", depth


def _depth(data) -> int:
    values = data.values() if isinstance(data, dict) else data if isinstance(data, list) else None
    return 0 if values is None else 1 + max(map(_depth, values), default=0)


_PARSE_EACH = """
import json, sys, time
from jaccli import yamlfile
if sys.argv[1] == "pure":
    yamlfile._FastLoader = None
out = []
for text in json.load(sys.stdin):
    start = time.process_time()
    try:
        yamlfile.parse(text, "deep.yaml")
        said = None
    except Exception as exc:
        said = f"{type(exc).__name__}: {exc}"
    out.append([said, time.process_time() - start])
print(json.dumps(out))
"""


@settings(max_examples=4, derandomize=True, deadline=None)
@given(st.lists(nested_yaml(101, 40000), min_size=8, max_size=8), st.sampled_from(["libyaml", "pure"]))
def test_deep_yaml_is_refused_at_once_with_its_place(cases, parser):
    """Any file nested more than 100 deep is refused, naming the line and column, in well
    under a second of CPU (a 40 KB file of ``[`` took 49 s when the pure-Python parser
    retried what libyaml refused), with libyaml or with the pure-Python parser alone. The
    CPU time is measured in a process of its own, per file."""
    out = subprocess.run([sys.executable, "-c", _PARSE_EACH, parser], input=json.dumps([t for t, _ in cases]),
                         capture_output=True, text=True, cwd=ROOT, timeout=300, check=True).stdout
    for (text, depth), (said, cpu) in zip(cases, json.loads(out)):
        where = f"{parser}, depth {depth}, {len(text)} characters: {text[:60]!r}"
        assert said is not None and "YAML nested too deeply: more than 100" in said, (where, said)
        assert said.startswith("InputError: deep.yaml:") and said.split(":")[2].isdigit(), (where, said)
        assert cpu < 1.0, (where, cpu)


@settings(max_examples=20, derandomize=True, deadline=None)
@given(nested_yaml(1, 100, flows=("[", "{a: ")), st.booleans())
def test_yaml_up_to_100_deep_still_parses(case, pure):
    from jaccli import yamlfile

    text, depth = case
    fast = yamlfile._FastLoader
    try:
        if pure:
            yamlfile._FastLoader = None
        data = yamlfile.parse(text, "deep.yaml")
    finally:
        yamlfile._FastLoader = fast
    assert _depth(data) == depth


@pytest.mark.parametrize("path", sorted(p for folder in ("examples", "jaccli/robots", "tests/data")
                                         for p in (ROOT / folder).glob("**/*.yaml") if "bad" not in p.parts),
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_the_project_yaml_files_parse_as_pyyaml_parses_them(path, monkeypatch):
    """Every example, built-in robot and test file outside tests/data/bad gives what
    pyyaml's own safe loader gives, with libyaml and with the pure-Python parser."""
    import yaml

    from jaccli import yamlfile

    text = path.read_text(encoding="utf-8")
    assert yamlfile.parse(text, str(path)) == yaml.safe_load(text)
    monkeypatch.setattr(yamlfile, "_FastLoader", None)
    assert yamlfile.parse(text, str(path)) == yaml.safe_load(text)


# ---------------------------------------------------------------- options: one finite number type

FLOAT_OPTIONS = [  # (command line before the option, option): every float option jaccli has
    (["singularities", "planar-2r", "-q", "0,1"], "--tol"),
    (["euler-zyz", "--matrix", "1,0,0,0,1,0,0,0,1"], "--tol"),
    (["velocity", "planar-2r", "-q", "0,1", "--twist", "1,0", "--rows", "vx,vy"], "--damping"),
    (["path", "planar-2r", "-q", "0,1", "--velocity", "1,0", "--rows", "vx,vy", "--duration", "1"], "--damping"),
    (["path", "planar-2r", "-q", "0,1", "--velocity", "1,0", "--rows", "vx,vy"], "--duration"),
    (["grade", "examples/grade/assignment.yaml"], "--rtol"),
    (["grade", "examples/grade/assignment.yaml"], "--atol"),
]


@FEW
@given(st.sampled_from(FLOAT_OPTIONS),
       st.sampled_from(["nan", "NaN", "-nan", "inf", "-inf", "Infinity", "1e999", "-1e400"]))
def test_every_float_option_refuses_nan_and_infinity_by_name(case, text):
    before, option = case
    res = invoke(*before, option, text)
    assert res.exit_code == 2 and f"'{option}'" in res.stderr, (res.exit_code, res.stderr)
    assert "Traceback" not in res.stderr


def test_every_float_option_is_the_shared_type():
    """No click.FloatRange or bare float left: those let NaN through."""
    from jaccli.commands.options import Number

    seen = []
    for command in main.commands.values():
        for p in command.params:
            if isinstance(p.type, (click.types.FloatParamType, click.FloatRange)) and not isinstance(p.type, Number):
                seen.append((command.name, p.name))
    assert seen == []


@FEW
@given(st.floats(1e100, 1e300).map(lambda x: f"{x:.6g}"))
def test_damping_whose_square_overflows_is_refused(text):
    """Up to 1e150 the rates are about sigma / lambda^2 (zero, finite); above, refused by name."""
    res = invoke("velocity", "planar-2r", "-q", "0,1", "--twist", "1,0", "--rows", "vx,vy", "--damping", text,
                 "--json")
    if float(text) > 1e150:
        assert res.exit_code == 2 and "'--damping'" in res.stderr
    else:
        assert res.exit_code == 0 and all(np.isfinite(json.loads(res.stdout)["qdot"]))


@FEW
@given(st.integers(1, 10**30).map(lambda k: -k))
def test_a_negative_seed_is_refused(seed):
    for args in (["singularities", "planar-2r", "--search"], ["grade", "examples/grade/assignment.yaml"]):
        res = invoke(*args, "--seed", seed)
        assert res.exit_code == 2 and "'--seed'" in res.stderr


@FEW
@given(st.sampled_from(["L1", "L2"]), st.lists(st.sampled_from(["1", "2", "0.5", "pi"]), min_size=2, max_size=4))
def test_a_parameter_given_twice_is_an_error(name, values):
    args = [x for v in values for x in ("-p", f"{name}={v}")]
    assert_one_error_line(invoke("fk", "planar-2r", *args, "-q", "0,0"), f"-p {name}", "twice")


# ---------------------------------------------------------------- non-finite results

@FEW
@given(st.floats(1e300, 1.7e308), st.sampled_from([0, 1]))
def test_rates_that_overflow_the_twist_are_refused(big, k):
    qdot = ["0", "0"]
    qdot[k] = qdot[1 - k] = repr(big)
    res = invoke("velocity", "planar-2r", "-q", "0,0", "--qdot", ",".join(qdot), "--json")
    xi = None
    with np.errstate(over="ignore"):
        xi = np.array([0.0, 2 * big + big, 0.0])  # J at q = 0: vy = 2 qdot1 + qdot2
    if np.isfinite(xi).all():
        assert res.exit_code == 0
    else:
        assert_one_error_line(res, "not finite", "--qdot")


@FEW
@given(st.floats(1e300, 1.7e308), st.integers(0, 5))
def test_a_wrench_whose_torques_overflow_is_refused(big, k):
    F = ["0"] * 6
    F[k] = repr(big)
    res = invoke("statics", "planar-2r", "-q", "0,0", "--wrench", ",".join(F), "--json")
    if res.exit_code == 0:
        tau = json.loads(res.stdout)["tau"]
        assert all(t is not None and np.isfinite(t) for t in tau)
    else:
        assert_one_error_line(res, "not finite", "--wrench")


def test_a_batch_line_whose_result_overflows_is_a_bad_line_and_the_others_are_written():
    res = invoke("statics", "planar-3r", "--batch", "-", "--wrench", "0,1e308,0,0,0,0", "--json", "--keep-going",
                 input="0,0,3.14159\n0,0,0\n")
    assert res.exit_code == 1
    assert len(res.stdout.splitlines()) == 1 and "line 2" in res.stderr and "not finite" in res.stderr


@FEW
@given(st.floats(1e10, 1e300), st.floats(1e10, 1e300))
def test_a_path_longer_than_the_float_range_is_refused(speed, duration):
    res = invoke("path", "planar-2r", "-q", "0,1", "--velocity", f"{speed!r},0", "--rows", "vx,vy",
                 "--duration", repr(duration))
    if not np.isfinite(speed * duration):
        assert_one_error_line(res, "--velocity", "--duration")
    else:
        assert "Traceback" not in res.stderr and res.exit_code in (0, 1, 2)


# ---------------------------------------------------------------- symbolic and search: bounded work

@settings(max_examples=8, derandomize=True, deadline=None)
@given(st.one_of(st.sampled_from(["((1+10^-300)^1000)^1000", "(1+1e-300)^5000", "1e-999*1e-999", "(3/7)^4000",
                                  "((1+2^-200)^100)^100"]),
                 st.tuples(st.integers(2, 99), st.integers(100, 999), st.integers(500, 5000))
                 .map(lambda t: f"((1 + {t[0]}^-{t[1]})^{t[2]})^{t[2]}")))
def test_exact_arithmetic_is_bounded(text):
    """Each of these has an exact value of millions of digits; jaccli goes to 30-digit floats
    where a number or a power would pass MAX_BITS, so what is left grows at most by
    MAX_BITS per token of the expression."""
    pytest.importorskip("sympy")
    from jaccli import symbolic
    from jaccli.expr import evaluate

    v = evaluate(text, {}, None, symbolic.arithmetic())
    if v.is_Rational:
        assert symbolic._bits(v) <= symbolic.MAX_BITS * len(text)
    assert abs(float(v)) < 1e300


def test_symbolic_refuses_a_long_chain_without_force(tmp_path):
    from jaccli.symbolic import MAX_JOINTS

    path = tmp_path / "long.yaml"
    path.write_text("joints:\n" + "  - {a: 1}\n" * (MAX_JOINTS + 1))
    assert_one_error_line(invoke("fk", path, "--symbolic"), "--force", f"{MAX_JOINTS + 1} joints")
    res = invoke("fk", "planar-2r", "--force")
    assert res.exit_code == 2 and "--symbolic" in res.stderr


def test_the_search_refuses_a_long_chain_and_works_in_bounded_chunks(tmp_path):
    from jaccli.singular import families as singular, measure

    path = tmp_path / "long.yaml"
    path.write_text("joints:\n" + "  - {a: 1}\n" * (singular.MAX_SEARCH_JOINTS + 1))
    assert_one_error_line(invoke("singularities", path, "--search"), "--search", "up to")
    # the chunk size keeps every batch of Jacobians within CHUNK_BYTES, whatever n
    chain = pytest.importorskip("conftest").load("puma560")
    sig = singular._Sigma(chain, range(6), "base", 6)
    step = measure.chunk_rows(chain, 7)
    assert step * 7 * chain.dof * 160 <= measure.CHUNK_BYTES
    Q = np.random.default_rng(0).uniform(-3, 3, size=(3 * step + 5, 6))
    s, s1, grad = sig.with_gradient(Q, list(range(6)))
    k = step + 3  # a row inside the second chunk, against a batch of one
    s_k, s1_k, grad_k = sig.with_gradient(Q[k:k + 1], list(range(6)))
    assert np.allclose(s[k], s_k[0]) and np.allclose(grad[k], grad_k[0])


LINKS = ["  - {a: 1}\n", "  - {a: 0.1, d: 0.2, alpha: 90}\n", "  - {type: prismatic, alpha: -90, a: 0.3}\n"]


def chain_text(draw, n):
    return "joints:\n" + "".join(draw(st.sampled_from(LINKS)) for _ in range(n))


@settings(max_examples=10, derandomize=True, deadline=None)
@given(st.data())
def test_the_search_on_a_long_chain_stops_at_once_saying_what_to_do_instead(data):
    """13 to 300 joints: refused before any work (once 45 s and 8.7 GB at 200 joints),
    naming the cap, the chain's length and what works on it."""
    from jaccli.singular import MAX_SEARCH_JOINTS

    n = data.draw(st.integers(MAX_SEARCH_JOINTS + 1, 300))
    res = invoke("singularities", "-", "--search", input=chain_text(data.draw, n))
    assert_one_error_line(res, f"up to {MAX_SEARCH_JOINTS} joints", f"has {n}", "--grid", "-q or --batch")


@settings(max_examples=6, derandomize=True, deadline=None)
@given(st.data())
def test_the_search_runs_up_to_the_cap(data):
    from jaccli.singular import MAX_SEARCH_JOINTS

    n = data.draw(st.integers(1, MAX_SEARCH_JOINTS))
    res = invoke("singularities", "-", "--search", "--samples", 6, "--json", input=chain_text(data.draw, n))
    assert res.exit_code == 0, res.stderr
    found = json.loads(res.stdout)
    assert found["samples"] == 6 and 1 <= found["generic_rank"] <= min(6, n)


@settings(max_examples=6, derandomize=True, deadline=None)
@given(st.data())
def test_a_grid_map_on_a_long_chain_works_in_bounded_chunks(data):
    """--grid has no cap: its configurations are taken in chunks of CHUNK_BYTES (742 MB
    at 200 joints and 181 x 181 points before, unbounded with --steps 1001), and the map
    is the same whatever the chunk size."""
    from jaccli.robotfile import parse_yaml, compile_document
    from jaccli.singular import grid_map, measure

    n = data.draw(st.integers(2, 200))
    text = chain_text(data.draw, n)
    res = invoke("singularities", "-", "--grid", "q1,q2", "--steps", 4, "--json", input=text)
    assert res.exit_code == 0, res.stderr
    chain = compile_document(parse_yaml(text, "chain"), "chain", text)
    whole = grid_map(chain, np.zeros(n), 0, 1, steps=5)
    assert measure.chunk_rows(chain) * chain.dof * 160 <= measure.CHUNK_BYTES
    small = data.draw(st.integers(1, 7))
    old = measure.CHUNK_BYTES
    measure.CHUNK_BYTES = small * n * 160  # chunks of `small` configurations
    try:
        assert measure.chunk_rows(chain) == small
        parts = grid_map(chain, np.zeros(n), 0, 1, steps=5)
    finally:
        measure.CHUNK_BYTES = old
    assert np.array_equal(parts.values, whole.values) and np.array_equal(parts.singular, whole.singular)


@FEW
@given(st.one_of(st.integers(1000, 6000).map(lambda k: "[" * k + "]" * k),
                 st.integers(309, 6000).map(lambda n: '{"T": [[1,0,0,' + "9" * n + '],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}'),
                 st.just('{"T": [[1,0,0,NaN],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}')),
       st.sampled_from(["stdin", "batch"]))
def test_hostile_json_for_euler_and_ik_is_one_error_line(doc, how):
    if how == "stdin":
        assert_one_error_line(invoke("euler-zyz", "-", input=doc + "\n"), "stdin")
        assert_one_error_line(invoke("ik", "planar-2r", "--rows", "vx,vy", "-", input=doc + "\n"), "stdin")
    else:
        res = invoke("ik", "planar-2r", "--rows", "vx,vy", "--batch", "-", input=doc + "\n")
        assert_one_error_line(res, "line 1")


def test_ik_seed_is_not_negative():
    res = invoke("ik", "planar-2r", "--xyz", "1,1,0", "--rows", "vx,vy", "--seed", "-1")
    assert res.exit_code == 2 and "'--seed'" in res.stderr


@settings(max_examples=15, derandomize=True, deadline=None)
@given(st.lists(st.integers(2, 99), min_size=2, max_size=6).map(lambda xs: "^".join(map(str, xs))),
       st.sampled_from(["", "-", "1/"]))
def test_symbolic_values_are_finite_floats_first(tower, sign):
    """A power tower such as 10^10^10 is refused by its float value before sympy tries it
    exactly (an integer of ten billion digits); what is finite comes back exact or as a float."""
    pytest.importorskip("sympy")
    from jaccli.errors import InputError
    from jaccli.symbolic import exact_number

    text = sign + tower
    try:
        v = exact_number(text, None, "-q: q1")
    except InputError as exc:
        assert "not a finite number" in exc.message or "beyond the float range" in exc.message
    else:
        assert np.isfinite(float(v))


@FEW
@given(st.one_of(st.integers(1000, 6000).map(lambda k: "[" * k + "]" * k),
                 st.integers(309, 6000).map(lambda n: '{"joints": ["q1", "q2"], "steps": [{"q": [0, ' + "9" * n + "]}]}")))
def test_hostile_json_for_draw_path_is_one_error_line(doc):
    assert_one_error_line(invoke("draw", "planar-2r", "--path", "--json", input=doc), "--path: standard input")


# ---------------------------------------------------------------- usage errors: one line, every command

COMMANDS = sorted(main.commands)


def _value_options(cmd):
    return [p for p in cmd.params if isinstance(p, click.Option) and not p.is_flag and not p._flag_needs_value]


@st.composite
def bad_command_lines(draw, name):
    """``(args, words)``: a command line with one usage mistake, and what the error names.

    The mistakes: an unknown option, a required argument left out, a value not among an
    option's choices, an option with its value left out (last on the line), an extra
    argument, a number option given a word."""
    cmd = main.commands[name]
    arguments = [p for p in cmd.params if isinstance(p, click.Argument)]
    robot = ["planar-2r"] if arguments and arguments[0].name == "robot" else []
    options = {o for p in cmd.params for o in p.opts + p.secondary_opts} | {"--help", "-h"}
    choices = [p for p in cmd.params if isinstance(p.type, click.Choice)]
    numbers = [p for p in _value_options(cmd) if isinstance(p.type, (click.types.IntParamType, click.types.FloatParamType))]
    kinds = ["unknown"] + ["no value"] * bool(_value_options(cmd)) + ["missing"] * any(a.required for a in arguments) + ["choice"] * bool(choices) \
        + ["extra"] * (not arguments) + ["number"] * bool(numbers)
    kind = draw(st.sampled_from(kinds))
    if kind == "unknown":
        bogus = draw(st.from_regex(r"--[a-z][a-z0-9-]{0,12}|-[a-zA-Z]", fullmatch=True).filter(lambda o: o not in options))
        return [name, *robot, bogus], [bogus]
    if kind == "no value":
        option = draw(st.sampled_from(_value_options(cmd))).opts[0]
        return [name, *robot, option], [option]
    if kind == "missing":
        return [name], ["Missing argument"]
    if kind == "choice":
        p = draw(st.sampled_from(choices))
        value = draw(st.text("abcxyz0123", min_size=1, max_size=8).filter(lambda v: v not in p.type.choices))
        return [name, *robot, p.opts[0], value], [p.opts[0]]
    if kind == "extra":
        return [name, draw(st.sampled_from(["x", "planar-2r", "1,2"]))], ["extra argument"]
    p = draw(st.sampled_from(numbers))
    return [name, *robot, p.opts[0], draw(st.sampled_from(["x", "1,,2", "one", "--"]))], [p.opts[0]]


@pytest.mark.parametrize("name", COMMANDS)
@settings(max_examples=12, derandomize=True, deadline=None)
@given(data=st.data())
def test_a_usage_error_is_one_error_line_for_every_command(name, data):
    """click's usage errors (which it prints after a usage line and a "Try …" line) are
    the project's one ``Error:`` line, exit 2, naming the option and the command's help."""
    args, words = data.draw(bad_command_lines(name))
    assert_one_error_line(invoke(*args), *words, f"{args[0]} --help'")


@pytest.mark.parametrize("args, words", [
    (["fkk", "planar-2r"], ["No such command 'fkk'", "Did you mean 'fk'", "main --help'"]),
    (["--bogus"], ["--bogus", "main --help'"]),
])
def test_a_usage_error_of_the_group_is_one_error_line(args, words):
    assert_one_error_line(invoke(*args), *words)
