"""jaccli against independent libraries: Pinocchio (test extra) and the Robotics Toolbox
(optional, ``pip install roboticstoolbox-python``). Each model is built from the DH table
with the library's own algebra, not from jaccli's chain."""

import numpy as np
import pytest
from conftest import BUILTINS, load, random_q, rtb_dh_robot

from jaccli.kinematics import fk, jacobian

RNG = np.random.default_rng(7)


def _pin_model(chain):
    pin = pytest.importorskip("pinocchio")

    def rot(axis, angle):
        return pin.SE3(pin.utils.rotate(axis, angle), np.zeros(3))

    def trans(x, y, z):
        return pin.SE3(np.eye(3), np.array([x, y, z], dtype=float))

    model = pin.Model()
    parent = 0
    placement = pin.SE3(chain.base)
    for row in chain.table:
        rev = row["type"] == "revolute"
        if chain.convention == "standard":
            joint_placement = placement
            post = (trans(0, 0, row["d"]) if rev else rot("z", row["theta"])) * trans(row["a"], 0, 0) * rot("x", row["alpha"])
        else:
            joint_placement = placement * rot("x", row["alpha"]) * trans(row["a"], 0, 0) * (
                trans(0, 0, row["d"]) if rev else rot("z", row["theta"]))
            post = pin.SE3.Identity()
        jm = pin.JointModelRZ() if rev else pin.JointModelPZ()
        parent = model.addJoint(parent, jm, joint_placement, row["name"])
        placement = post
    frame = pin.Frame("tool", parent, 0, placement * pin.SE3(chain.tool), pin.FrameType.OP_FRAME)
    fid = model.addFrame(frame)
    return pin, model, fid


@pytest.mark.parametrize("name", BUILTINS)
def test_against_pinocchio(name):
    chain = load(name)
    pin, model, fid = _pin_model(chain)
    data = model.createData()
    offsets = np.array([r["offset"] for r in chain.table])
    for _ in range(25):
        q = random_q(chain, RNG)
        qp = q + offsets
        pin.framesForwardKinematics(model, data, qp)
        assert np.allclose(fk(chain, q), data.oMf[fid].homogeneous, atol=1e-12)
        pin.computeJointJacobians(model, data, qp)
        J_world = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        J_local = pin.getFrameJacobian(model, data, fid, pin.LOCAL)
        assert np.allclose(jacobian(chain, q, "base"), J_world, atol=1e-12)
        assert np.allclose(jacobian(chain, q, "tool"), J_local, atol=1e-12)


@pytest.mark.parametrize("name", BUILTINS)
def test_against_robotics_toolbox(name):
    rtb = pytest.importorskip("roboticstoolbox")
    chain = load(name)
    robot = rtb_dh_robot(rtb, chain)
    for _ in range(25):
        q = random_q(chain, RNG)
        assert np.allclose(fk(chain, q), robot.fkine(q).A, atol=1e-12)
        assert np.allclose(jacobian(chain, q, "base"), robot.jacob0(q), atol=1e-12)
        assert np.allclose(jacobian(chain, q, "tool"), robot.jacobe(q), atol=1e-12)


def test_rtb_puma_model_itself():
    """Corke's own Puma560 object (not rebuilt from our table) agrees with ours."""
    rtb = pytest.importorskip("roboticstoolbox")
    puma = rtb.models.DH.Puma560()
    chain = load("puma560")
    for _ in range(10):
        q = random_q(chain, RNG)
        assert np.allclose(fk(chain, q), puma.fkine(q).A, atol=1e-4)  # d1 rounding: 0.6718 vs 0.67183
        assert np.allclose(jacobian(chain, q), puma.jacob0(q), atol=1e-4)
