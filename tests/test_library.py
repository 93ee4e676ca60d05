"""The library stands without the command line: ``import jaccli`` computes fk, J and IK
with neither click nor rich loaded, raises jaccli's own exceptions, and no module outside
jaccli/cli.py and jaccli/commands/ (and ``python -m jaccli``) imports click, rich or
those two, even inside a function."""

import ast
import importlib
import json
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import jaccli
from jaccli.kinematics import fk
from jaccli.robotfile import load

PACKAGE = pathlib.Path(jaccli.__file__).resolve().parent
ROOT = PACKAGE.parent
CLI_ONLY = ("click", "rich")


def _imports(tree: ast.AST, package: str = "jaccli"):
    """(line, absolute module name) of every import in ``tree``, at any depth; ``package``:
    the package the file is in, for relative imports."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")[:len(package.split(".")) - node.level + 1] if node.level else []
            module = ".".join(base + ([node.module] if node.module else []))
            yield node.lineno, module
            for alias in node.names:  # `from . import cli`: a module, maybe
                yield node.lineno, f"{module}.{alias.name}"


def _offences(name: str) -> bool:
    """Click or rich, or jaccli's command line (which imports click)."""
    return name.split(".")[0] in CLI_ONLY or name in ("jaccli.cli", "jaccli.commands") or \
        name.startswith("jaccli.commands.")


def test_only_the_command_line_imports_click_or_rich():
    offenders, seen = [], 0
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        if rel in ("cli.py", "__main__.py") or rel.startswith("commands/"):
            continue
        seen += 1
        package = ".".join(["jaccli", *path.relative_to(PACKAGE).parent.parts])
        for line, module in _imports(ast.parse(path.read_text(encoding="utf-8"), str(path)), package):
            if _offences(module):
                offenders.append(f"jaccli/{rel}:{line}: imports {module}")
    assert seen > 20 and not offenders, offenders


def test_the_walk_would_see_an_import_inside_a_function():
    tree = ast.parse("def f():\n    if True:\n        from rich.table import Table\n    import click.testing\n"
                     "from ..commands import tables\nfrom .. import cli\nfrom .. import rows\n")
    found = {m for _, m in _imports(tree, "jaccli.grade") if _offences(m)}
    assert found == {"rich.table.Table", "rich.table", "click.testing", "jaccli.commands", "jaccli.commands.tables",
                     "jaccli.cli"}


PROBE = """
import json, sys
import numpy as np
import jaccli

out = {}
for spec, tip in (("puma560", None), ("tests/data/urdf/ur5.urdf", "tool0")):
    chain = jaccli.load(spec, tip=tip)
    q = np.linspace(-0.6, 0.7, chain.dof)
    T = jaccli.fk(chain, q)
    J = jaccli.jacobian(chain, q)
    found = jaccli.ik.solve(chain, T)
    out[spec] = {"T": T.tolist(), "J": J.tolist(), "success": bool(found.success[0]),
                 "q_ik": found.q[0].tolist()}
try:
    jaccli.load("no-such-robot")
except jaccli.JaccliError as exc:
    out["error"] = [type(exc).__module__, type(exc).__name__, [c.__module__ for c in type(exc).__mro__],
                    exc.exit_code, exc.message]
out["loaded"] = sorted(m for m in sys.modules if m.split(".")[0] in ("click", "rich"))
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def probe():
    """The probe's results, from a fresh interpreter at the repository root."""
    res = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, cwd=ROOT, check=True)
    return json.loads(res.stdout)


def test_import_jaccli_computes_without_click_or_rich(probe):
    assert probe["loaded"] == []


@pytest.mark.parametrize("spec, tip", [("puma560", None), ("tests/data/urdf/ur5.urdf", "tool0")])
def test_the_front_door_gives_fk_jacobian_and_ik(probe, spec, tip, monkeypatch):
    """Checked against the same chain here: J by central differences of fk (position
    rows: dp/dq; rotation rows: the axial vector of dR/dq · Rᵀ), IK by fk of its answer."""
    monkeypatch.chdir(ROOT)
    chain = load(spec, tip=tip)
    got = probe[spec]
    q = np.linspace(-0.6, 0.7, chain.dof)
    T = np.array(got["T"])
    assert np.allclose(T, fk(chain, q), atol=1e-12)
    h, J = 1e-6, np.empty((6, chain.dof))
    for i in range(chain.dof):
        dq = np.zeros(chain.dof)
        dq[i] = h
        dT = (fk(chain, q + dq) - fk(chain, q - dq)) / (2 * h)
        W = dT[:3, :3] @ T[:3, :3].T
        J[:, i] = np.r_[dT[:3, 3], W[2, 1], W[0, 2], W[1, 0]]
    assert np.allclose(np.array(got["J"]), J, atol=1e-7)
    assert got["success"] and np.allclose(fk(chain, np.array(got["q_ik"])), T, atol=1e-9)


def test_a_bad_robot_raises_jaccli_input_error_not_a_click_class(probe):
    module, name, mro_modules, exit_code, message = probe["error"]
    assert (module, name, exit_code) == ("jaccli.errors", "InputError", 2)
    assert not any(m.startswith("click") for m in mro_modules), mro_modules
    assert message.startswith("no-such-robot: no such file or built-in robot")


def test_errors_are_plain_one_line_exceptions():
    with pytest.raises(jaccli.InputError) as exc:
        jaccli.load("no-such-robot")
    assert isinstance(exc.value, jaccli.JaccliError) and type(exc.value).__mro__[2] is Exception
    assert str(exc.value) == exc.value.message
    assert jaccli.InputError("two\nlines\x1b[31m").message == "two lines\\x1b[31m"


def test_the_command_maps_the_error_to_one_line_and_exit_2(run):
    res = run("fk", "no-such-robot", "-q", "0")
    assert res.exit_code == 2 and res.stderr.startswith("Error: no-such-robot: no such file or built-in robot")
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr


def test_the_front_door_names_resolve_and_unknown_names_do_not():
    for name in jaccli.__all__:
        assert getattr(jaccli, name) is not None, name
    assert jaccli.load is load and jaccli.ik is importlib.import_module("jaccli.ik")
    with pytest.raises(AttributeError):
        jaccli.no_such_name  # noqa: B018
    assert {"load", "fk", "jacobian", "ik", "InputError"} <= set(dir(jaccli))
