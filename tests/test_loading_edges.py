"""Loading a URDF that is partly broken: a mimic naming a joint the file lacks refuses
only the chains through it (the others load, with a warning naming it), and
``validate`` lists the loading warnings without changing its exit status."""

from __future__ import annotations

import json
import string

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from jaccli.cli import main
from jaccli.errors import InputError
from jaccli.kinematics import fk
from jaccli.urdf import load_urdf


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def joint(name, parent, child, rng, mimic=None, limits=(-1.0, 1.0)):
    xyz = " ".join(repr(float(v)) for v in rng.uniform(-0.5, 0.5, 3))
    rpy = " ".join(repr(float(v)) for v in rng.uniform(-3, 3, 3))
    axis = " ".join(repr(float(v)) for v in rng.normal(size=3))
    m = f'<mimic joint="{mimic}" multiplier="0.5"/>' if mimic else ""
    return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>'
            f'<limit lower="{limits[0]!r}" upper="{limits[1]!r}" effort="1" velocity="1"/>{m}</joint>')


def two_arms(rng, n_a, n_b, bad_at, typo, b_follows):
    """Arm a (a1 … a{n_a}) whose joint a{bad_at} mimics ``typo`` (no such joint), arm b
    (b1 … b{n_b}), from one base; b1 mimics j_a{bad_at} when ``b_follows``. Returns the
    URDF and the same URDF with the bad mimic removed (the oracle for arm b)."""
    links = ['<link name="base"/>'] + [f'<link name="{arm}{k}"/>' for arm, n in (("a", n_a), ("b", n_b))
                                       for k in range(1, n + 1)]
    joints, fixed = [], []
    for arm, n in (("a", n_a), ("b", n_b)):
        for k in range(1, n + 1):
            parent = "base" if k == 1 else f"{arm}{k - 1}"
            state = rng.bit_generator.state
            mimic = typo if (arm, k) == ("a", bad_at) else (f"j_a{bad_at}" if (arm, k) == ("b", 1) and b_follows else None)
            joints.append(joint(f"j_{arm}{k}", parent, f"{arm}{k}", rng, mimic=mimic))
            rng.bit_generator.state = state
            fixed.append(joint(f"j_{arm}{k}", parent, f"{arm}{k}", rng,
                               mimic=None if (arm, k) == ("a", bad_at) else mimic))
    body = "".join(links)
    return (f'<robot name="two">{body}{"".join(joints)}</robot>', f'<robot name="two">{body}{"".join(fixed)}</robot>')


names = st.text(string.ascii_letters + string.digits + "_", min_size=1, max_size=10).filter(
    lambda s: not s.startswith(("j_a", "j_b")))


@settings(max_examples=25, derandomize=True, deadline=None)
@given(n_a=st.integers(1, 3), n_b=st.integers(1, 3), data=st.data(), typo=names,
       b_follows=st.booleans(), seed=st.integers(0, 2**31))
def test_a_mimic_of_a_missing_joint_refuses_only_its_chains(n_a, n_b, data, typo, b_follows, seed):
    bad_at = data.draw(st.integers(1, n_a))
    text, fixed = two_arms(np.random.default_rng(seed), n_a, n_b, bad_at, typo, b_follows)
    with pytest.raises(InputError) as exc:
        load_urdf(text, "two.urdf", tip=f"a{n_a}")
    assert f'joint \'j_a{bad_at}\': <mimic joint="{typo}">: no joint named {typo!r}' in exc.value.message
    if b_follows:  # b1 follows the broken mimic: refused as well, naming it
        with pytest.raises(InputError) as exc:
            load_urdf(text, "two.urdf", tip=f"b{n_b}")
        assert f'<mimic joint="{typo}">' in exc.value.message
        return
    chain = load_urdf(text, "two.urdf", tip=f"b{n_b}")
    (warning,) = chain.warnings
    assert f"'j_a{bad_at}' mimics {typo!r}" in warning and "refused" in warning
    oracle = load_urdf(fixed, "fixed.urdf", tip=f"b{n_b}")
    assert chain.variables == oracle.variables and oracle.warnings == ()
    Q = np.random.default_rng(1).uniform(-1, 1, (10, chain.dof))
    assert np.array_equal(fk(chain, Q), fk(oracle, Q))
    res = run("fk", _write(text), "--tip", f"b{n_b}", "-q", ",".join(["0"] * chain.dof), "--json")
    assert res.exit_code == 0 and res.stderr.count("Warning:") == 1 and typo in res.stderr
    res = run("info", _write(text))  # the tree view of the file reads too
    assert res.exit_code == 0, res.stderr


def _write(text, name="two.urdf"):
    import tempfile
    import pathlib

    path = pathlib.Path(tempfile.mkdtemp(prefix="jaccli-test-")) / name
    path.write_text(text)
    return path


def test_validate_lists_loading_warnings_with_the_exit_status_unchanged():
    rng = np.random.default_rng(0)
    reversed_limits = ('<robot name="r"><link name="base"/><link name="l1"/>'
                       + joint("j1", "base", "l1", rng, limits=(1.0, -1.0)) + "</robot>")
    path = _write(reversed_limits, "reversed.urdf")
    res = run("validate", path)
    assert res.exit_code == 0
    lines = res.stdout.splitlines()
    assert any(line.startswith(f"{path}: warning: joint 'j1': its lower limit 1 is above its upper limit")
               for line in lines)
    assert lines[-1] == f"{path}: valid (1 warning)"
    data = json.loads(run("validate", path, "--json").stdout)
    assert data["files"][0]["valid"] and len(data["files"][0]["warnings"]) == 1
    text, _ = two_arms(np.random.default_rng(1), 2, 2, 1, "nosuch", False)
    path = _write(text)
    res = run("validate", path, "--json")
    assert res.exit_code == 1  # the chain through the broken mimic is a problem
    (entry,) = json.loads(res.stdout)["files"]
    assert any('<mimic joint="nosuch">' in p for p in entry["problems"])
    assert any("'j_a1' mimics 'nosuch'" in w for w in entry["warnings"])
