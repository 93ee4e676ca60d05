"""`jaccli validate` lists every problem of a file in one run: schema and rule problems,
those of `-p` overrides, and the rules after a number that failed to evaluate, each once.

The files are generated: a healthy robot (DH or chain form) with several independent
faults, each on a joint of its own (or in the parameters, the base, a `-p` override), and
the report must name every fault once, at its place and line, and nothing else.
"""

import json

import pytest
import yaml

from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from jaccli.cli import main

# A fault: (where, change, place, words). ``where`` is "joint" (``change`` edits that joint's
# row in place), "doc" (edits the document) or "-p" (``change`` is the override). ``place``:
# what the problem line names after "FILE:LINE: " ("joints[k]" is filled in), or "-p" for
# an override's problem (no line); ``words``: what its message says.
COMMON = {
    "duplicate name": ("joint", lambda r: r.update(name="j0"), "joints[k].name", "'j0' is used twice"),
    "limits reversed": ("joint", lambda r: r.update(limits=[1, -1]), "joints[k].limits", "lower limit"),
    "limit not a number": ("joint", lambda r: r.update(limits=["bad", 1]), "joints[k].limits[0]",
                           "unknown name 'bad'"),
    "negative mass": ("joint", lambda r: r.update(mass=-1), "joints[k].mass", "cannot be negative"),
    "mimic of no joint": ("joint", lambda r: r.update(mimic={"joint": "nope"}), "joints[k].mimic",
                          "mimics 'nope'"),
    "mimic with an offset": ("joint", lambda r: r.update(mimic={"joint": "j0"}, offset=0.5), "joints[k].offset",
                             "goes in its mimic entry"),
    "unknown key": ("joint", lambda r: r.update(colour="red"), "joints[k]", "'colour'"),
    "parameter not a number": ("doc", lambda d: d["parameters"].update(L3="nope"), "parameters.L3",
                               "unknown name 'nope'"),
    "base not rigid": ("doc", lambda d: d.update(base=[[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
                       "base", "not a rigid transform"),
    "-p of no parameter": ("-p", "L9=1", "-p L9", "has no parameter 'L9'"),
    "-p not a number": ("-p", "L2=zz", "-p L2=zz", "unknown name 'zz'"),
}
DH = {**COMMON,
      "theta of a revolute joint": ("joint", lambda r: r.update(theta=10), "joints[k].theta", "theta is its variable"),
      "d of a prismatic joint": ("joint", lambda r: r.update(type="prismatic", d=0.1), "joints[k].d",
                                 "d is its variable"),
      "unknown parameter": ("joint", lambda r: r.update(a="L1"), "joints[k].a", "unknown name 'L1'"),
      "alpha not a number": ("joint", lambda r: r.update(alpha="ninety"), "joints[k].alpha", "unknown name 'ninety'"),
      "a of the wrong type": ("joint", lambda r: r.update(a=[1]), "joints[k].a", "must be a number")}
CHAIN = {**COMMON,
         "origin not a number": ("joint", lambda r: r.update(origin={"xyz": ["Lx", 0, 0]}), "joints[k].origin.xyz[0]",
                                 "unknown name 'Lx'"),
         "axis without a direction": ("joint", lambda r: r.update(axis=[0, 0, 0]), "joints[k].axis", "no direction"),
         "axis not a number": ("joint", lambda r: r.update(axis=[0, 0, "bad"]), "joints[k].axis[2]",
                               "unknown name 'bad'"),
         "continuous with limits": ("joint", lambda r: r.update(type="continuous", limits=[-1, 1]), "joints[k].limits",
                                    "a continuous joint has no limits")}


def robot(form, faults, catalogue):
    """(YAML text, -p arguments, expected [(line or None, place, words)]) of a healthy
    robot of ``form`` with ``faults`` (names in ``catalogue``), one joint per joint fault
    after a healthy first joint j0. Each joint is one line of JSON (a YAML flow mapping),
    so joint k is on line 5 + k."""
    doc = {"convention": form, "parameters": {"L2": 0.4}, "joints": [], "name": "generated"}
    healthy = (lambda k: {"name": f"j{k}", "a": "L2" if k else 0.3, "alpha": 0.5}) if form == "standard" else \
        (lambda k: {"name": f"j{k}", "origin": {"xyz": ["L2", 0, 0.1 * k]}, "axis": [0, 1, 1]})
    doc["joints"].append(healthy(0))
    expected, params = [], []
    for name in faults:
        where, change, place, words = catalogue[name]
        if where == "joint":
            row = healthy(len(doc["joints"]))
            change(row)
            k = len(doc["joints"])
            doc["joints"].append(row)
            expected.append((5 + k, place.replace("joints[k]", f"joints[{k}]"), words))
        elif where == "doc":
            change(doc)
            expected.append(("doc", place, words))
        else:
            params += ["-p", change]
            expected.append((None, place, words))
    lines = [f"convention: {doc['convention']}", f"parameters: {json.dumps(doc['parameters'])}",
             f"name: {doc['name']}", "joints:"] + [f"  - {json.dumps(r)}" for r in doc["joints"]]
    if "base" in doc:
        lines.append(f"base: {json.dumps(doc['base'])}")
    # lines: 1 convention, 2 parameters, 3 name, 4 joints:, 5 + k joint k; the base last
    expected = [((2 if place.startswith("parameters") else len(lines)) if line == "doc" else line, place, words)
                for line, place, words in expected]
    return "\n".join(lines) + "\n", params, expected


def validate(tmp_path, text, params):
    path = tmp_path / "robot.yaml"
    path.write_text(text)
    res = CliRunner().invoke(main, ["validate", str(path), *params], catch_exceptions=False)
    return path, res


def check_every_fault_named_once(tmp_path, form, faults, catalogue):
    text, params, expected = robot(form, faults, catalogue)
    path, res = validate(tmp_path, text, params)
    assert res.exit_code == 1, (text, res.stdout, res.stderr)
    assert res.stderr == ""
    lines = res.stdout.splitlines()
    assert len(lines) == len(faults), (faults, text, lines)
    for (line, place, words), fault in zip(expected, faults):
        head = f"{path}:{line}: {place}: " if line else f"{path}: {place}"
        named = [out for out in lines if out.startswith(head) and words in out]
        assert len(named) == 1, (fault, head, words, text, lines)


def test_the_healthy_robots_are_valid_and_load(tmp_path):
    for form in ("standard", "chain"):
        text, params, _ = robot(form, [], {})
        path, res = validate(tmp_path, text, params)
        assert res.exit_code == 0 and res.stdout == f"{path}: valid\n", res.stdout
        fk = CliRunner().invoke(main, ["fk", str(path), "-q", "0.1", "-p", "L2=0.5", "--json"])
        assert fk.exit_code == 0, fk.stderr


FAULTS = settings(max_examples=30, derandomize=True, deadline=None,
                  suppress_health_check=[HealthCheck.function_scoped_fixture])


@FAULTS
@given(st.lists(st.sampled_from(sorted(DH)), min_size=2, max_size=8, unique=True))
def test_validate_names_every_fault_of_a_dh_file_once(tmp_path, faults):
    check_every_fault_named_once(tmp_path, "standard", faults, DH)


@FAULTS
@given(st.lists(st.sampled_from(sorted(CHAIN)), min_size=2, max_size=8, unique=True))
def test_validate_names_every_fault_of_a_chain_form_file_once(tmp_path, faults):
    """Among them numbers that fail to evaluate: the rules of the joints after them (axes,
    names, mimics, limits) are still checked."""
    check_every_fault_named_once(tmp_path, "chain", faults, CHAIN)


def test_every_fault_at_once(tmp_path):
    """The whole catalogue in one file each, in both forms."""
    check_every_fault_named_once(tmp_path, "standard", sorted(DH), DH)
    check_every_fault_named_once(tmp_path, "chain", sorted(CHAIN), CHAIN)


def test_a_mimic_cycle_is_named_once_and_validate_ends(tmp_path):
    """Mimics that follow each other in a cycle, or follow no joint: validate used to loop
    for ever on them while collecting problems."""
    text = ("joints:\n  - {name: q1, a: 1}\n  - {name: q2, a: 1, mimic: {joint: nope}}\n"
            "  - {name: q3, a: 1, mimic: {joint: q4}}\n  - {name: q4, a: 1, mimic: {joint: q3}}\n")
    path, res = validate(tmp_path, text, [])
    assert res.exit_code == 1
    assert res.stdout.splitlines() == [
        f"{path}:3: joints[1].mimic: mimics 'nope', which is not a moving joint of this chain "
        "(joints: q1, q2, q3, q4)",
        f"{path}:5: joints[3].mimic: mimic joints follow each other in a cycle: q3 -> q4 -> q3"]


@pytest.mark.parametrize("n", [3, 40, 400])
@pytest.mark.parametrize("kind", ["mapping", "list"])
@pytest.mark.parametrize("where", ["joints", "parameters", "a joint's a", "a joint"])
def test_a_large_misplaced_value_is_named_by_its_shape_not_copied(run, tmp_path, where, kind, n):
    """A schema message names where a wrong value is and its shape; it never copies a
    large value onto the line (a mapping of joints used to be printed whole)."""
    big = {f"key{i}": "x" * 70 for i in range(n)} if kind == "mapping" else ["x" * 70] * n
    doc = {"joints": big} if where == "joints" else \
        {"parameters": big if kind == "list" else {"L1": big}, "joints": [{"a": 1}]} if where == "parameters" else \
        {"joints": [{"a": big}]} if where == "a joint's a" else {"joints": [big]}
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(doc))
    res = run("validate", f)
    assert res.exit_code == 1 and str(f) in res.stdout + res.stderr
    for line in (res.stdout + res.stderr).splitlines():
        assert "x" * 60 not in line and len(line) < 400 + len(str(f)), line
