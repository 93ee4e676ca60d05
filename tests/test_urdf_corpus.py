"""Every URDF that example-robot-data ships (tests/corpus.py), read as a user would.

Each file with a moving joint loads, or is refused for the reason listed in REFUSED
(reviewed one by one: each is a fault in the file that Pinocchio refuses too). For up to
three chains per file, fk, the Jacobian in both frames (--frame base = Pinocchio
LOCAL_WORLD_ALIGNED, tool = LOCAL) and every link frame equal Pinocchio's own model of
the file (``buildModelFromXML``, joints matched by name) to 1e-9 at random
configurations, and ``export`` gives back the same chain.

Mimic joints go through Pinocchio's mimic support (``mimic=True``). Where Pinocchio
cannot build that (a mimic whose source sits on another branch: romeo, talos_full_v2),
its model without mimics is evaluated at the mimic values the file states (read here
with lxml), the Jacobian columns are combined by the chain rule
(``∂θ_m/∂q_s = multiplier``), and the Jacobian is also checked against finite
differences of fk.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import fd_jacobian
from corpus import chains, name, urdf_paths

from jaccli.chainfile import export_yaml
from jaccli.errors import InputError
from jaccli.kinematics import fk, jacobian, link_frames
from jaccli.robotfile import compile_document, load, parse_yaml

TOL = 1e-9
PATHS = urdf_paths()
pytestmark = pytest.mark.skipif(not PATHS, reason="example-robot-data is not installed")

# file -> what the error must say. Reviewed: each is a real fault in the file, and
# Pinocchio refuses the file too.
# file -> (a tip, what the error of its chain must say): chains refused, the file not
PARTLY = {
    # finger joints mimic "index_q1" etc., which the file does not have (it has
    # Left_index_q1 and Right_index_q1); Pinocchio's mimic loader refuses the file ("The
    # parent joint of the mimic joint is not in the kinematic tree"), its default loader
    # and pybullet load it: the chains through those joints are refused, the others load
    "alex_description/urdf/alex_psyonic_hands.urdf": (
        "Left_index_anchor", "<mimic joint=\"index_q1\">: no joint named 'index_q1'; nearest: Left_index_q1"),
}
REFUSED = {
    # <robot> without a name, which URDF requires; urdfdom: "No name given for the robot"
    "ur_description/urdf/ur3.urdf": "the <robot> element has no name attribute",
}

RESULTS: dict[str, list] = {"files": [], "accepted": [], "refused": [], "static": [], "chains": [], "error": [0.0]}


def _mimics(path) -> dict[str, tuple[str, float, float]]:
    """{joint: (source, multiplier, offset)} as the file states them (lxml, not jaccli)."""
    from lxml import etree

    root = etree.parse(str(path), etree.XMLParser(resolve_entities=False, no_network=True)).getroot()
    out = {}
    for j in root.iter("{*}joint"):
        m = j.find("{*}mimic")
        if m is not None:
            out[j.get("name")] = (m.get("joint"), float(m.get("multiplier", 1)), float(m.get("offset", 0)))
    return out


class Oracle:
    """Pinocchio's model of one file; ``evaluate(values, base, tip, columns)`` gives
    T base->tip, J in base axes, J in tip axes, the columns of the named variables."""

    def __init__(self, path):
        self.pin = pin = pytest.importorskip("pinocchio")
        xml = path.read_text(encoding="utf-8")
        self.file_mimics = _mimics(path)
        try:
            self.model, self.folded = pin.buildModelFromXML(xml, mimic=True), True
        except (RuntimeError, ValueError):  # a mimic Pinocchio cannot place: see the module docstring
            self.model, self.folded = pin.buildModelFromXML(xml), False
        self.data = self.model.createData()

    def _driver(self, joint):
        """(variable, multiplier, offset): θ_joint = m q_var + o, from the file's mimics."""
        mult, off, seen = 1.0, 0.0, set()
        while joint in self.file_mimics and joint not in seen:
            seen.add(joint)
            src, m, o = self.file_mimics[joint]
            mult, off, joint = mult * m, mult * o + off, src
        return joint, mult, off

    def q(self, values):
        m = self.model
        q = self.pin.neutral(m)
        for jname, jm in zip(m.names, m.joints):
            if jm.nq == 0 or jname == "universe":
                continue
            if not self.folded and jname in self.file_mimics:
                var, mult, off = self._driver(jname)
                v = mult * values.get(var, 0.3) + off
            else:
                v = values.get(jname, 0.3)
            q[jm.idx_q:jm.idx_q + jm.nq] = [math.cos(v), math.sin(v)] if jm.nq == 2 else [v]
        return q

    def frame(self, link):
        return self.model.getFrameId(link, self.pin.FrameType.BODY)

    def evaluate(self, values, base, tip, columns):
        pin, m, d = self.pin, self.model, self.data
        q = self.q(values)
        pin.framesForwardKinematics(m, d, q)
        Tb, Tt = d.oMf[self.frame(base)].homogeneous, d.oMf[self.frame(tip)].homogeneous
        T = np.linalg.inv(Tb) @ Tt
        if not columns:
            return T, None, None
        Jw = pin.computeFrameJacobian(m, d, q, self.frame(tip), pin.LOCAL_WORLD_ALIGNED)
        Jl = pin.computeFrameJacobian(m, d, q, self.frame(tip), pin.LOCAL)
        if self.folded:
            cols = [m.joints[m.getJointId(n)].idx_v for n in columns]
            Jw, Jl = Jw[:, cols], Jl[:, cols]
        else:  # chain rule: each joint's column, times ∂θ/∂q, into its driving variable's
            A = np.zeros((m.nv, len(columns)))
            for jname, jm in zip(m.names, m.joints):
                if jm.nv == 1 and jname != "universe":
                    var, mult, _ = self._driver(jname)
                    if var in columns:
                        A[jm.idx_v, columns.index(var)] += mult
            Jw, Jl = Jw @ A, Jl @ A
        R = Tb[:3, :3].T
        return T, np.vstack([R @ Jw[:3], R @ Jw[3:]]), Jl


def _error(a, b) -> float:
    return float(np.abs(np.asarray(a) - np.asarray(b)).max())


def _check_chain(chain, oracle, base, tip, rng, trials=3) -> float:
    worst = 0.0
    for _ in range(trials):
        q = rng.uniform(-1.5, 1.5, chain.dof)
        values = dict(zip(chain.variables, q))
        T, Jb, Jl = oracle.evaluate(values, base, tip, chain.variables)
        errors = [_error(fk(chain, q), T), _error(jacobian(chain, q, "base"), Jb),
                  _error(jacobian(chain, q, "tool"), Jl)]
        frames = link_frames(chain, q)
        for k, row in enumerate(chain.table):
            errors.append(_error(frames[k], oracle.evaluate(values, base, row["child"], [])[0]))
        if not oracle.folded:
            assert _error(jacobian(chain, q), fd_jacobian(lambda x: fk(chain, x), q)) < 1e-6
        worst = max(worst, *errors)
        assert worst < TOL, (base, tip, errors)
    return worst


def _check_export(chain, rng):
    copy = compile_document(parse_yaml(export_yaml(chain), "export"), "export")
    assert copy.variables == chain.variables
    Q = rng.uniform(-1.5, 1.5, (4, chain.dof))
    assert _error(fk(copy, Q), fk(chain, Q)) < 1e-12
    assert _error(jacobian(copy, Q, "tool"), jacobian(chain, Q, "tool")) < 1e-12
    assert [j.limits for j in copy.variable_joints] == [j.limits for j in chain.variable_joints]


@pytest.mark.parametrize("path", PATHS, ids=[name(p) for p in PATHS])
def test_corpus_file(path):
    key = name(path)
    RESULTS["files"].append(key)
    if key in REFUSED:
        with pytest.raises(InputError) as exc:
            load(str(path))
        assert REFUSED[key] in exc.value.message and "\n" not in exc.value.message
        RESULTS["refused"].append(key)
        return
    pairs = chains(path)
    if key in PARTLY:
        tip, message = PARTLY[key]
        with pytest.raises(InputError) as exc:
            load(str(path), tip=tip)
        assert message in exc.value.message and "\n" not in exc.value.message
        loaded = []
        for base, tip in pairs:
            try:
                loaded.append((base, tip, load(str(path), base=base, tip=tip)))
            except InputError as err:
                assert "mimic joint=" in err.message
        assert loaded and all("the file lacks" in " ".join(c.warnings) for *_, c in loaded)
        pairs = tuple((b, t) for b, t, _ in loaded)
    if not pairs:  # no moving joint at all (a quadrotor body, a frame set): nothing to compare
        text = path.read_text(encoding="utf-8")
        assert not any(f'type="{t}"' in text for t in ("revolute", "continuous", "prismatic")), key
        RESULTS["static"].append(key)
        return
    RESULTS["accepted"].append(key)
    oracle = Oracle(path)
    rng = np.random.default_rng(len(key))
    for base, tip in pairs:
        chain = load(str(path), base=base, tip=tip)
        err = _check_chain(chain, oracle, base, tip, rng)
        RESULTS["error"][0] = max(RESULTS["error"][0], err)
        RESULTS["chains"].append((key, base, tip, chain.dof))
        _check_export(chain, rng)


def test_corpus_counts():
    """The counts, written where the CI log shows them (pytest -s / -rA)."""
    if not RESULTS["files"]:
        pytest.skip("the corpus tests did not run in this process")
    assert len(RESULTS["accepted"]) >= 60
    print(f"\ncorpus: {len(RESULTS['files'])} files, {len(RESULTS['accepted'])} accepted, "
          f"{len(RESULTS['refused'])} refused ({', '.join(RESULTS['refused'])}), "
          f"{len(RESULTS['static'])} without a moving joint ({', '.join(RESULTS['static'])}), "
          f"{len(RESULTS['chains'])} chains compared, largest error {RESULTS['error'][0]:.2e}")


def test_off_chain_mimics_are_one_variable():
    """PR2's right fingertip: r_finger_joint and r_finger_tip_joint both mimic
    l_finger_joint, which is on the other finger: one variable, named after it."""
    path = next((p for p in PATHS if p.name == "pr2.urdf"), None)
    if path is None:
        pytest.skip("no pr2.urdf in this example-robot-data")
    chain = load(str(path), base="r_gripper_palm_link", tip="r_gripper_r_finger_tip_link")
    assert chain.variables == ["r_gripper_l_finger_joint"]
    assert [j.mimic for j in chain.joints] == ["r_gripper_l_finger_joint"] * 2
    _check_chain(chain, Oracle(path), "r_gripper_palm_link", "r_gripper_r_finger_tip_link",
                 np.random.default_rng(1))
