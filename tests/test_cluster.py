"""Beyond one machine (docs/cluster.md): chains pickle, and a Dask sweep writes the CLI's bytes.

The Dask test needs the ``cluster`` extra (``dask[distributed]``, in ``test`` too): it
starts a LocalCluster of two worker processes, runs :func:`jaccli.cluster.sweep` and
compares every file with what ``jaccli jacobian|fk ROBOT --batch FILE --format csv|json``
writes for the same configurations.
"""

import os
import pathlib
import pickle

import numpy as np
import pytest

from jaccli import cluster, robots
from jaccli.kinematics import fk, jacobian, link_frames
from jaccli.robotfile import load

ROOT = pathlib.Path(__file__).resolve().parents[1]

CHAIN_FORM = """\
convention: chain
angle_unit: deg
joints:
  - {name: shoulder, type: revolute, origin: {xyz: [0, 0, 0.3], rpy: [10, 0, 0]}, axis: [0, 0, 1], limits: [-170, 170]}
  - {name: elbow, type: continuous, origin: {xyz: [0.5, 0, 0]}, axis: [0, 0.6, 0.8], mass: 1.2, com: [0.2, 0, 0]}
  - {name: flange, type: fixed, origin: {xyz: [0.4, 0, 0]}}
  - {name: slide, type: prismatic, axis: [0, 1, 0], limits: [0, 0.2]}
  - {name: finger, type: revolute, origin: {xyz: [0.05, 0, 0]}, axis: [0, 1, 0], mimic: {joint: drive, multiplier: -1}}
  - {name: tip, type: revolute, origin: {xyz: [0.03, 0, 0]}, axis: [0, 1, 0], mimic: {joint: elbow, multiplier: 0.5, offset: 3}}
off_chain:
  - {name: drive, type: revolute, limits: [0, 45]}
tool: {xyz: [0, 0, 0.1], rpy: [0, 90, 0]}
"""

ROBOTS = [(name, {}) for name in robots.names()] + [
    ("examples/spherical-rrp.yaml", {}),  # a DH file with a prismatic joint
    ("examples/panda.yaml", {}),  # modified DH
    ("chain-form", {}),  # written below: mimic joints, an off-chain variable, a fixed joint
    ("tests/data/urdf/panda.urdf", {"tip": "panda_hand_tcp"}),
    ("tests/data/urdf/ur5.urdf", {"tip": "tool0"}),
    ("benchmarks/panda.urdf", {}),
]


@pytest.mark.parametrize("spec, where", ROBOTS, ids=[spec for spec, _ in ROBOTS])
def test_chains_pickle(tmp_path, spec, where):
    """A chain sent to another process (pickle, as Dask and multiprocessing do) computes
    the same fk, J and link frames, bit for bit; before and after its compiled plan is
    cached on it, and for a URDF both from the file and from the cache of compiled chains."""
    if spec == "chain-form":
        spec = tmp_path / "arm.yaml"
        spec.write_text(CHAIN_FORM)
    path = ROOT / spec
    spec = str(path) if path.exists() else spec
    Q = np.random.default_rng(5).uniform(-2, 2, (9, load(spec, **where).dof))
    for _ in range(2):  # the second load of a URDF comes from the cache
        chain = load(spec, **where)
        fresh = pickle.loads(pickle.dumps(chain))
        expected = fk(chain, Q), jacobian(chain, Q), jacobian(chain, Q, frame="tool"), link_frames(chain, Q)
        used = pickle.loads(pickle.dumps(chain))  # with the compiled plan on it
        for copy in (fresh, used):
            assert copy.variables == chain.variables and copy.name == chain.name
            got = fk(copy, Q), jacobian(copy, Q), jacobian(copy, Q, frame="tool"), link_frames(copy, Q)
            for a, b in zip(expected, got):
                assert np.array_equal(a, b)


def test_configurations_are_a_function_of_seed_and_part():
    chain = load("scara")  # revolute and prismatic joints with limits
    a = cluster.configurations(chain, 500, seed=3, part=2)
    assert np.array_equal(a, cluster.configurations(chain, 500, seed=3, part=2))
    assert not np.array_equal(a, cluster.configurations(chain, 500, seed=3, part=1))
    for k, j in enumerate(chain.variable_joints):
        lo, hi = j.limits or ((-np.pi, np.pi) if j.type == "revolute" else (-1, 1))
        assert lo <= a[:, k].min() and a[:, k].max() <= hi
        assert a[:, k].max() - a[:, k].min() > 0.9 * (hi - lo)  # spread over the range


def _batch_file(path: pathlib.Path, Q: np.ndarray) -> str:
    """Q as a --batch file: one line per configuration, every double as repr (exact)."""
    path.write_text("".join(",".join(map(repr, q)) + "\n" for q in Q.tolist()))
    return str(path)


@pytest.mark.parametrize("fmt", ["csv", "json"])
def test_batch_text_is_the_cli_output(run, tmp_path, fmt):
    """Without Dask: batch_text of fk and of J in either frame, also of no configuration."""
    chain = load("puma560")
    for Q in (cluster.configurations(chain, 300, seed=1), np.zeros((0, 6))):
        file = _batch_file(tmp_path / "q.txt", Q)
        for command, options in (("fk", {}), ("jacobian", {}), ("jacobian", {"frame": "tool"})):
            argv = [command, "puma560", "--batch", file, "--format", fmt] + [f"--{k}={v}" for k, v in options.items()]
            res = run(*argv)
            assert res.exit_code == 0, res.stderr
            assert cluster.batch_text(chain, Q, command, fmt, **options) == res.stdout
        if fmt == "csv":
            res = run("jacobian", "puma560", "--batch", file, "--format", "csv", "--no-header")
            assert cluster.batch_text(chain, Q, header=False) == res.stdout


def test_dask_sweep_matches_the_cli(run, tmp_path):
    """The recipe of docs/cluster.md on two worker processes: each part file is the CLI's
    output for that part's configurations, byte for byte (a built-in in csv, a URDF in
    JSON Lines, fk of the URDF in csv), and the last part holds the rest."""
    import distributed  # the test extra has it: this runs in CI, never skipped

    panda = str(ROOT / "benchmarks" / "panda.urdf")
    cases = [("puma560", "jacobian", "csv"), (panda, "jacobian", "json"), (panda, "fk", "csv")]
    total, count = 2500, 1000
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=":0") as lc, \
            distributed.Client(lc) as client:
        pids = set(client.run(os.getpid).values())
        assert len(pids) == 2 and os.getpid() not in pids  # two worker processes
        for k, (robot, command, fmt) in enumerate(cases):
            chain = load(robot)
            pattern = str(tmp_path / f"sweep{k}" / f"part-{{:03d}}.{fmt}")
            written = cluster.sweep(chain, total, count, pattern, seed=11, command=command, fmt=fmt).compute()
            assert written == [1000, 1000, 500]
    for k, (robot, command, fmt) in enumerate(cases):
        chain = load(robot)
        for part, n in enumerate([1000, 1000, 500]):
            Q = cluster.configurations(chain, n, seed=11, part=part)
            res = run(command, robot, "--batch", _batch_file(tmp_path / "q.txt", Q), "--format", fmt)
            assert res.exit_code == 0, res.stderr
            got = (tmp_path / f"sweep{k}" / f"part-{part:03d}.{fmt}").read_bytes()
            assert got == res.stdout_bytes, (robot, command, fmt, part)
            assert got.count(b"\n") == n + (fmt == "csv")
