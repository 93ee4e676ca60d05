"""Statics: the joint torques that hold a wrench at the tool, and those that hold gravity.

Everything is batched over ``N`` configurations ``Q`` of shape (N, n) and works on any
:class:`~jaccli.chain.Chain` (standard or modified DH, URDF, base and tool transforms,
prismatic and mimic joints).

Conventions (README, "Conventions"):

* ``F = [f; n]`` (rows ``fx fy fz nx ny nz``) is the force and moment **the end effector
  exerts on the environment**, taken at the tool origin. ``wrench_frame="base"`` gives its
  components in base axes, ``"tool"`` in tool axes. The wrench rows pair with the twist
  rows ``[v; ω]``: the power is ``fᵀv + nᵀω``.
* ``τ`` are the joint torques (forces for prismatic joints) the motors apply to hold the
  arm in equilibrium while it exerts ``F``: ``τ = Jᵀ F`` (the lecture's virtual work,
  ``δw = Fᵀ δX − τᵀ δq = 0``). Pinocchio's ``computeStaticTorque(q, f_ext)`` is
  ``g(q) − Jᵀ f_ext`` with ``f_ext = −F`` the force *on* the robot, the same quantity.
* Gravity: ``τ_g`` are the torques the motors apply to hold the arm still against
  gravity, Pinocchio's ``computeGeneralizedGravity`` and RTB's ``gravload``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .chain import PRISMATIC, Chain
from .errors import InputError
from .kinematics import forward, jacobian_from_pose, joint_values
from .transforms import rot_axis

WRENCH_ROWS = ["fx", "fy", "fz", "nx", "ny", "nz"]
STANDARD_GRAVITY = (0.0, 0.0, -9.81)


def _batch(chain: Chain, q) -> tuple[np.ndarray, bool]:
    """``q`` as (N, n), and whether it was a single configuration (n,)."""
    Q = np.asarray(q, dtype=float)
    if Q.ndim not in (1, 2) or Q.shape[-1] != chain.dof:
        raise ValueError(f"q must have shape (n,) or (N, n) with n = {chain.dof}, got {Q.shape}")
    return np.atleast_2d(Q), Q.ndim == 1


def _wrench_batch(wrench, N: int) -> np.ndarray:
    """The wrench (6,) or (N, 6) as (N, 6)."""
    return np.broadcast_to(np.asarray(wrench, dtype=float), (N, 6))


def _check_frame(wrench_frame: str) -> None:
    if wrench_frame not in ("base", "tool"):
        raise ValueError(f"wrench_frame must be 'base' or 'tool', not {wrench_frame!r}")


def joint_torques(chain: Chain, Q: np.ndarray, wrench, wrench_frame: str = "base") -> np.ndarray:
    """τ = Jᵀ F: the torques that hold the wrench ``F`` the tool exerts: (N, n).

    ``Q`` is (N, n), or (n,) for one configuration (then τ is (n,)).
    ``J`` is the geometric Jacobian of the tool origin in the axes of ``wrench_frame``
    (:func:`jaccli.kinematics.jacobian_from_pose`: a mimic joint's column is already
    added into its source's, times the multiplier). ``wrench`` is (6,) or (N, 6),
    ``[fx fy fz nx ny nz]`` at the tool origin.
    """
    _check_frame(wrench_frame)
    Q, single = _batch(chain, Q)
    J = jacobian_from_pose(chain, forward(chain, Q), wrench_frame)
    tau = np.einsum("nij,ni->nj", J, _wrench_batch(wrench, Q.shape[0]))
    return tau[0] if single else tau


# ---------------------------------------------------------------- the recursion


def _motion(joint, theta: np.ndarray) -> np.ndarray:
    """M(θ): rotation by θ about the joint's axis, or translation by θ along it: (N, 4, 4)."""
    M = np.zeros(theta.shape + (4, 4))
    M[:, 3, 3] = 1.0
    if joint.type == PRISMATIC:
        M[:, :3, :3] = np.eye(3)
        M[:, :3, 3] = theta[:, None] * joint.axis
    else:
        M[:, :3, :3] = rot_axis(joint.axis, theta)
    return M


def _identity(T: np.ndarray) -> bool:
    return bool(np.allclose(T, np.eye(4), rtol=0, atol=1e-15))


def _after_motion(chain: Chain, joint) -> bool:
    """Whether the recursion frame of ``joint`` is the frame after its motion.

    The joint's axis is fixed (with the same coordinates, ``joint.axis``) both in the
    frame after ``pre`` and in the frame after ``pre · M(θ)``, and both have their origin
    on the axis. For standard DH (``pre`` = I) the former is DH frame i−1, whose z axis is
    joint i's axis. Otherwise, when ``post`` is the identity (modified DH, URDF), the
    latter is the link frame i (Craig's frame i, the URDF child link).
    """
    return chain.convention != "standard" and _identity(joint.post)


def recursion_frames(chain: Chain) -> list[str]:
    """The name of the frame each joint's row of the recursion is written in.

    ``"DH frame i-1"`` for standard DH, ``"DH frame i"`` for modified DH (Craig's frame
    i), ``"frame i"`` (the child link of joint i) for URDF and other chains whose
    ``post`` is the identity, ``"frame i-1"`` when ``pre`` is, else
    ``"axis frame of <joint>"`` (the frame after the joint's ``pre``). When the chain's
    table names the links (URDF: ``child``, ``parent``) the name follows in parentheses.
    """
    dh = "DH " if chain.convention in ("standard", "modified") else ""
    rows = chain.table if len(chain.table) == len(chain.joints) else [{}] * len(chain.joints)
    names = []
    for i, (joint, row) in enumerate(zip(chain.joints, rows), start=1):
        if _after_motion(chain, joint):
            link = row.get("child")
            names.append(f"{dh}frame {i}" + (f" ({link})" if link else ""))
        elif _identity(joint.pre):
            link = row.get("parent")
            names.append(f"{dh}frame {i - 1}" + (f" ({link})" if link else ""))
        else:
            names.append(f"axis frame of {joint.name}")
    return names


@dataclass
class Recursion:
    """What the outward-in recursion computes for N configurations (no N axis for one).

    ``tau``: (N, n) joint torques in variable order. ``f``, ``n``: (N, m, 3), for each
    chain joint ``i`` the force and moment transmitted to its link from the link before
    (the seed's ``ⁱf_i``, ``ⁱn_i``), in the joint's recursion frame (``frames[i]``), the
    moment about that frame's origin. ``frames``: the frames' names
    (:func:`recursion_frames`).
    """

    tau: np.ndarray
    f: np.ndarray
    n: np.ndarray
    frames: list[str]


def recursive_torques(chain: Chain, Q: np.ndarray, wrench, wrench_frame: str = "base") -> Recursion:
    """The lecture's iterative statics, from the tool back to the base, in link frames.

    Start with the wrench in tool axes at the tool origin (``f_{n+1}``, ``n_{n+1}``;
    base-axes components are rotated by the tool's ``Rᵀ``). Then for each joint i from the
    last to the first, with ``R_{i+1}^i`` and ``P_{i+1}^i`` the orientation and origin of
    the next frame (the next joint's, or the tool's) in frame i::

        f_i = R_{i+1}^i f_{i+1}
        n_i = R_{i+1}^i n_{i+1} + P_{i+1}^i × f_i
        τ_i = n_iᵀ z_i  (revolute)      τ_i = f_iᵀ z_i  (prismatic)

    where frame i is a frame in which joint i's axis ``z_i`` is fixed, with its origin on
    that axis (:func:`recursion_frames`; for standard DH that is DH frame i−1, whose z is
    the axis, so ``τ_i = n_{i-1}ᵀ z_{i-1}`` there). The local transforms come from the
    chain's constant pieces and each joint's motion ``M(θ)``, not from the global frames.
    A mimic joint's τ_i is added into its source variable times the multiplier (the
    chain rule, as the Jacobian does).
    """
    _check_frame(wrench_frame)
    Q, single = _batch(chain, Q)
    N, m = Q.shape[0], len(chain.joints)
    F = _wrench_batch(wrench, N)
    theta = joint_values(chain, Q)
    motions = [_motion(j, theta[:, i]) for i, j in enumerate(chain.joints)]
    after = [_after_motion(chain, j) for j in chain.joints]

    f = F[:, :3].copy()
    n = F[:, 3:].copy()
    if wrench_frame == "base":
        Rt = forward(chain, Q).T[:, :3, :3]
        f = np.einsum("nji,nj->ni", Rt, f)
        n = np.einsum("nji,nj->ni", Rt, n)

    f_all = np.empty((N, m, 3))
    n_all = np.empty((N, m, 3))
    tau = np.zeros((N, chain.dof))
    for i in range(m - 1, -1, -1):
        joint = chain.joints[i]
        # T_{i+1}^i: from frame i (after pre_i, or after pre_i M_i) to the next frame
        T = joint.post if after[i] else motions[i] @ joint.post
        if i + 1 < m:
            T = T @ chain.joints[i + 1].pre
            if after[i + 1]:
                T = T @ motions[i + 1]
        else:
            T = T @ chain.tool
        T = np.broadcast_to(T, (N, 4, 4))
        R, P = T[:, :3, :3], T[:, :3, 3]
        f = np.einsum("nij,nj->ni", R, f)
        n = np.einsum("nij,nj->ni", R, n) + np.cross(P, f)
        f_all[:, i], n_all[:, i] = f, n
        tau_i = (f if joint.type == PRISMATIC else n) @ joint.axis
        tau[:, joint.source] += joint.multiplier * tau_i
    if single:
        tau, f_all, n_all = tau[0], f_all[0], n_all[0]
    return Recursion(tau=tau, f=f_all, n=n_all, frames=recursion_frames(chain))


# ---------------------------------------------------------------- gravity


def link_masses(chain: Chain) -> tuple[np.ndarray, np.ndarray]:
    """Each chain joint's link mass (m,) and centre of mass in its link frame (m, 3).

    A link with a mass but no ``com`` has its centre of mass at the link frame's origin
    (as a URDF ``<inertial>`` without ``<origin>``). A link without a mass is an
    :class:`~jaccli.errors.InputError` naming every such link.
    """
    missing = [j.name for j in chain.joints if j.mass is None]
    if missing:
        raise InputError(f"{chain.name}: gravity needs the mass of every link; "
                         f"no mass for the link of {', '.join(missing)} "
                         "(give 'mass' and 'com' per joint in the robot file)")
    mass = np.array([j.mass for j in chain.joints], dtype=float)
    com = np.array([np.zeros(3) if j.com is None else j.com for j in chain.joints], dtype=float)
    return mass, com


def gravity_torques(chain: Chain, Q: np.ndarray, g=STANDARD_GRAVITY) -> np.ndarray:
    """τ_g = −Σ_i J_{v,c_i}ᵀ m_i g: the torques that hold the arm still against gravity: (N, n).

    ``g`` is the gravity vector in base axes (default ``(0, 0, −9.81)``), ``c_i`` link i's
    centre of mass (``Joint.com`` in the link frame, the frame after ``post_i``), ``m_i``
    its mass. ``J_{v,c_i}`` is the linear-velocity Jacobian of the point ``c_i``: joint
    k ≤ i contributes ``z_k × (c_i − o_k)`` (revolute) or ``z_k`` (prismatic). Summing over
    the links beyond each joint, with ``M_k = Σ_{i≥k} m_i`` and ``S_k = Σ_{i≥k} m_i c_i``::

        τ_{g,k} = −z_kᵀ ((S_k − M_k o_k) × g)    (revolute)
        τ_{g,k} = −M_k z_kᵀ g                     (prismatic)

    times the joint's multiplier, added into its source variable. The minus sign: the
    motors cancel gravity's pull. Same quantity as Pinocchio's
    ``computeGeneralizedGravity`` and RTB's ``gravload``; it is also ``∂V/∂q`` with the
    potential energy ``V = −Σ m_i gᵀ c_i``.
    """
    Q, single = _batch(chain, Q)
    mass, com = link_masses(chain)
    g = np.asarray(g, dtype=float)
    pose = forward(chain, Q, frames=True)
    assert pose.frames is not None  # asked for
    c = np.einsum("nmij,mj->nmi", pose.frames[:, :, :3, :3], com) + pose.frames[:, :, :3, 3]
    M = np.cumsum(mass[::-1])[::-1]  # (m,)  mass beyond joint k
    S = np.cumsum((mass[:, None] * c)[:, ::-1], axis=1)[:, ::-1]  # (N, m, 3)
    rev = np.array([j.type != PRISMATIC for j in chain.joints])
    moment = np.cross(S - M[:, None] * pose.o, g)  # (N, m, 3)
    per_joint = np.where(rev, -np.einsum("nmi,nmi->nm", pose.z, moment), -M * (pose.z @ g))
    tau = np.zeros((Q.shape[0], chain.dof))
    for k, joint in enumerate(chain.joints):
        tau[:, joint.source] += joint.multiplier * per_joint[:, k]
    return tau[0] if single else tau
