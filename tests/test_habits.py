"""What the project promises about itself: the changelog names the version jaccli prints,
the package ships its type information, and its records pickle (to another process, as
a cluster's workers need them)."""

import pathlib
import pickle
import re

import numpy as np
import pytest

import jaccli
from jaccli import drawing, ik, kinematics
from jaccli.dh import extract
from jaccli.output import Block, Field, Report, Result
from jaccli.robotfile import load

ROOT = pathlib.Path(__file__).resolve().parent.parent


def test_the_changelog_top_entry_is_the_version_jaccli_prints(run):
    versions = re.findall(r"^## \[([^\]]+)\]", (ROOT / "CHANGELOG.md").read_text(encoding="utf-8"), re.M)
    assert versions and versions[0] == jaccli.__version__, versions
    assert len(versions) == len(set(versions)), versions
    res = run("--version")
    assert res.exit_code == 0 and res.stdout.split()[-1] == versions[0], res.stdout


def test_the_package_ships_py_typed():
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+
    assert (ROOT / "jaccli" / "py.typed").is_file()
    data = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert "py.typed" in data["tool"]["setuptools"]["package-data"]["jaccli"]


def _same(a, b):
    """Equal records, field by field (arrays by value)."""
    assert type(a) is type(b)
    names = [n for n in getattr(a, "__slots__", ()) or vars(a)]
    for name in names:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, np.ndarray) or isinstance(x, list) and x and isinstance(x[0], np.ndarray):
            assert all(np.array_equal(u, v) for u, v in zip(x, y, strict=True)), name
        elif not callable(x):
            assert x == y, name


def test_chains_and_results_pickle():
    rng = np.random.default_rng(5)
    chain = load("puma560")
    Q = rng.uniform(-np.pi, np.pi, (4, chain.dof))
    T = kinematics.fk(chain, Q)  # compiles the chain's plan, kept on the chain
    copy = pickle.loads(pickle.dumps(chain))
    assert np.array_equal(kinematics.fk(copy, Q), T)
    assert np.array_equal(kinematics.jacobian(copy, Q), kinematics.jacobian(chain, Q))

    solved = ik.solve(chain, T)
    assert solved.success.all() and np.allclose(kinematics.fk(chain, solved.q), T, atol=1e-9)
    back = pickle.loads(pickle.dumps(solved))
    assert np.array_equal(back.q, solved.q) and back.reason == solved.reason and back.rows == solved.rows

    sk = drawing.skeleton(chain, Q, frames=True)
    _same(pickle.loads(pickle.dumps(sk)), sk)
    ell = drawing.ellipsoid(chain, Q, "velocity")
    _same(pickle.loads(pickle.dumps(ell)), ell)
    table = extract(chain, "standard")
    for row in table.rows:
        assert pickle.loads(pickle.dumps(row)).as_dict().keys() == row.as_dict().keys()

    result = Result({"T": T}, constants={"frame": "base"},
                    show=[Field("T", "T", "T", ["x", "y", "z", ""], ["n", "o", "a", "p"])])
    report = result.report(0, chain, Q[0])
    back = pickle.loads(pickle.dumps(report))
    assert back.data.keys() == report.data.keys() and np.array_equal(back.data["T"], T[0])
    assert [b.title for b in back.blocks] == [b.title for b in report.blocks]
    assert isinstance(back.blocks[0], Block) and back.status == 0 and isinstance(back, Report)
