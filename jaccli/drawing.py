"""What ``jaccli draw`` draws, as numbers: points, joint axes, frames and ellipsoids.

Everything is in base coordinates and batched over ``Q`` of shape (N, n); nothing here
imports matplotlib (the picture is made by :mod:`jaccli.render` from these arrays, and
``draw --format json`` writes them as they are).

* **Points** ``O_0 … O_m`` and the tool origin: ``O_0`` is the base frame's origin,
  ``O_i`` the origin of link frame i (``base · A_1 ⋯ A_i``: DH frame i, or the URDF
  child link), then the origin of ``T = base · A_1 ⋯ A_m · tool``. The links are the
  segments between successive points.
* **Axes**: joint i's axis ``z`` through the point ``o`` it turns about (revolute) or
  slides along (prismatic), from :func:`jaccli.kinematics.forward`, the same ``z`` and
  ``o`` the Jacobian's columns are built from (``[z × (O_n − o); z]`` or ``[z; 0]``).
  For standard DH that is ``z_{i-1}`` at ``O_{i-1}``; for modified DH ``z_i`` at
  ``O_i`` (Craig's frames); for URDF the joint axis at the joint origin.
* **Frames**: the base frame and the tool frame, and with ``frames=True`` every link
  frame, named as the robot file counts them (:func:`frame_names`).
* **Ellipsoids** of the translational rows ``J_s`` (a selection of vx, vy, vz) with the
  SVD ``J_s = U Σ Vᵀ`` (Yoshikawa, "Manipulability of robotic mechanisms", IJRR 4(2),
  1985; Siciliano et al., *Robotics: Modelling, Planning and Control*, §3.9):

  - velocity: ``{v = J_s q̇ : ‖q̇‖ ≤ 1}``, semi-axes ``σ_i u_i``;
  - force: ``{F : ‖J_sᵀ F‖ ≤ 1}`` (the tool forces that unit joint torques hold),
    semi-axes ``u_i / σ_i``.

  At a singular configuration (rank below the number of rows, with the rank rule of
  :func:`jaccli.singular.measures`) the velocity ellipsoid is flat: it has no extent
  along the lost directions, the left null space of ``J_s``; the force ellipsoid is
  unbounded along them (a force there needs no joint torque).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .chain import REVOLUTE, Chain
from .kinematics import forward, jacobian_from_pose

KINDS = ("velocity", "force")
PLANAR_TOL = 1e-9


# ---------------------------------------------------------------- the arm


@dataclass(slots=True)
class Skeleton:
    """The arm at N configurations.

    ``points`` (N, m + 2, 3): ``O_0 … O_m`` and the tool origin. ``axis_origin``,
    ``axis_direction`` (N, m, 3): each chain joint's axis (unit) and a point on it.
    ``joints``, ``types``: the chain joints' names and types (m). ``frame_names``,
    ``frame_labels``: the drawn frames (base, link frames with ``frames=True``, tool)
    and their short labels; ``frames`` (N, F, 4, 4). ``axis_labels``: the name of each
    joint's axis in the file's convention (``z0`` for joint 1 of a standard DH table).
    """

    points: np.ndarray
    axis_origin: np.ndarray
    axis_direction: np.ndarray
    joints: list[str]
    types: list[str]
    frames: np.ndarray
    frame_names: list[str]
    frame_labels: list[str]
    axis_labels: list[str]


def frame_names(chain: Chain) -> list[tuple[str, str]]:
    """``(name, label)`` of the base frame and of each link frame, in chain order.

    Standard DH: ``DH frame i`` (the frame after row i, whose z is joint i+1's axis);
    modified DH (Craig): ``frame i`` (the frame on joint i's axis); URDF: ``frame i``
    with the link's name (the child link of joint i; the base link for frame 0); other
    chains: ``frame i``. The label is the index, ``0`` … ``m``.
    """
    prefix = "DH frame" if chain.convention == "standard" else "frame"
    rows = chain.table if chain.convention == "urdf" and len(chain.table) == len(chain.joints) else None
    out = []
    for i in range(len(chain.joints) + 1):
        link = None
        if rows:
            link = rows[0].get("parent") if i == 0 else rows[i - 1].get("child")
        out.append((f"{prefix} {i}" + (f" ({link})" if link else ""), str(i)))
    return out


def axis_labels(chain: Chain) -> list[str]:
    """The name of each joint's axis: ``z{i-1}`` (standard DH), ``z{i}`` (modified DH),
    else ``j{i}``, the axis of joint i (a URDF axis need not be a frame's z)."""
    if chain.convention == "standard":
        return [f"z{i}" for i in range(len(chain.joints))]
    if chain.convention == "modified":
        return [f"z{i + 1}" for i in range(len(chain.joints))]
    return [f"j{i + 1}" for i in range(len(chain.joints))]


def skeleton(chain: Chain, Q, frames: bool = False) -> Skeleton:
    """Points, joint axes and frames of the arm at each configuration of ``Q`` (N, n)."""
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    pose = forward(chain, Q, frames=True)
    N = Q.shape[0]
    links = pose.frames  # (N, m, 4, 4)
    assert links is not None  # asked for
    base = np.broadcast_to(chain.base, (N, 4, 4))
    points = np.concatenate([base[:, None, :3, 3], links[:, :, :3, 3], pose.T[:, None, :3, 3]], axis=1)
    names = frame_names(chain)
    shown = [base[:, None], pose.T[:, None]]
    fnames, flabels = [names[0][0]], [names[0][1]]
    if frames:
        shown.insert(1, links)
        fnames += [n for n, _ in names[1:]]
        flabels += [lab for _, lab in names[1:]]
    fnames.append("tool")
    flabels.append("tool")
    return Skeleton(points=points, axis_origin=np.array(pose.o), axis_direction=np.array(pose.z),
                    joints=[j.name for j in chain.joints], types=[j.type for j in chain.joints],
                    frames=np.concatenate(shown, axis=1), frame_names=fnames, frame_labels=flabels,
                    axis_labels=axis_labels(chain))


def is_planar(chain: Chain, sk: Skeleton) -> bool:
    """Whether the arm moves in the base xy plane: every joint revolute about an axis
    parallel to the base z axis (``|z × e_z| ≤ 1e-9``) at every configuration drawn."""
    if not chain.joints or any(t != REVOLUTE for t in sk.types):
        return False
    z = sk.axis_direction
    return bool(np.all(np.hypot(z[..., 0], z[..., 1]) <= PLANAR_TOL))


def reach(sk: Skeleton) -> float:
    """A length for sizing arrows: the largest extent of the points, at least the
    longest distance of a point from the base (1 when the arm is a single point)."""
    P = sk.points.reshape(-1, 3)
    span = float(np.max(P.max(axis=0) - P.min(axis=0)))
    far = float(np.max(np.linalg.norm(P - sk.points[0, 0], axis=1)))
    size = max(span, far)
    return size if size > 0 else 1.0


def spread(N: int, most: int) -> np.ndarray:
    """Up to ``most`` indices spread evenly over 0 … N−1, the first and the last included."""
    return np.unique(np.linspace(0, N - 1, min(N, most)).round().astype(int))


# ---------------------------------------------------------------- ellipsoids


@dataclass(slots=True)
class Ellipsoid:
    """The manipulability ellipsoids of the translational rows at N configurations.

    ``kind``: velocity | force; ``rows``: the row names used (from vx, vy, vz);
    ``center`` (N, 3): the tool origin; ``sigma`` (N, k): singular values of ``J_s``;
    ``rank`` (N,); ``directions`` (N, r, 3): the left singular vectors ``u_i`` as 3-vectors
    in base coordinates (zero in the rows not selected), the sign fixed so that the
    largest component is positive; ``lost`` (N lists of (d, 3) arrays): an orthonormal
    basis of the lost directions (:func:`jaccli.singular.measures`, in a basis that
    reads ``vz`` as ``vz``); ``lost_names``: those directions in words.
    """

    kind: str
    rows: list[str]
    center: np.ndarray
    sigma: np.ndarray
    rank: np.ndarray
    directions: np.ndarray
    lost: list[np.ndarray]
    lost_names: list[list[str]]
    tolerance: np.ndarray

    def semi_axes(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """The finite, non-zero semi-axes of configuration ``i``, longest first: vectors
        (d, 3) and their lengths (d,). Velocity ``σ_j u_j``, force ``u_j / σ_j``, over
        the ``rank`` singular values above the tolerance."""
        d = int(self.rank[i])
        s, U = self.sigma[i, :d], self.directions[i, :d]
        lengths = s if self.kind == "velocity" else 1.0 / s[::-1]
        U = U if self.kind == "velocity" else U[::-1]
        return U * lengths[:, None], lengths

    def as_dict(self, i: int) -> dict:
        """The JSON object of configuration ``i`` (schemas/draw.schema.json)."""
        axes, lengths = self.semi_axes(i)
        return {"kind": self.kind, "rows": self.rows, "center": self.center[i], "semi_axes": axes,
                "lengths": lengths, "singular_values": self.sigma[i], "rank": int(self.rank[i]),
                "degenerate": bool(len(self.lost[i])),
                "lost_directions": [{"direction": v, "name": name}
                                    for v, name in zip(self.lost[i], self.lost_names[i])]}


def ellipsoid(chain: Chain, Q, kind: str = "velocity", rows=(0, 1, 2), tol: float | None = None) -> Ellipsoid:
    """The ``kind`` ellipsoid of the rows ``rows`` (indices among vx, vy, vz = 0, 1, 2) of
    the base-frame Jacobian at each configuration of ``Q`` (N, n); see the module docstring.

    Rank and lost directions come from :func:`jaccli.singular.measures` with the same
    rows and tolerance, so the drawing calls singular what ``jaccli singularities`` does.
    """
    from . import singular

    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, not {kind!r}")
    rows = sorted(int(r) for r in rows)
    if not rows or any(r not in (0, 1, 2) for r in rows):
        raise ValueError(f"ellipsoid rows must be among vx, vy, vz (0, 1, 2), not {rows}")
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    tol = singular.DEFAULT_TOL if tol is None else tol
    pose = forward(chain, Q)
    J = jacobian_from_pose(chain, pose, "base")[:, rows, :]  # (N, r, n)
    U, S, _ = np.linalg.svd(J, full_matrices=True)
    M = singular.measures(chain, Q, rows, "base", tol)
    N, r = J.shape[0], J.shape[1]
    D = np.zeros((N, r, 3))
    D[:, :, rows] = np.swapaxes(U, -1, -2)  # row j: u_j in base coordinates
    D *= _positive_sign(D)[:, :, None]
    names = [singular.ROW_NAMES[k] for k in rows]
    lost, lost_names = [], []
    for basis in M.lost_directions:
        basis = basis * _positive_sign(basis)[:, None]
        B = np.zeros((len(basis), 3))
        B[:, rows] = basis
        lost.append(B)
        lost_names.append([singular.combination(v, names) for v in basis])
    return Ellipsoid(kind=kind, rows=names, center=np.array(pose.T[:, :3, 3]), sigma=S, rank=M.rank,
                     directions=D, lost=lost, lost_names=lost_names, tolerance=M.tolerance)


def _positive_sign(V: np.ndarray) -> np.ndarray:
    """±1 per vector of ``V`` (..., 3) making its largest-magnitude component positive."""
    if V.size == 0:
        return np.ones(V.shape[:-1])
    k = np.argmax(np.abs(V), axis=-1)
    s = np.sign(np.take_along_axis(V, k[..., None], axis=-1)[..., 0])
    return np.where(s == 0, 1.0, s)


# ---------------------------------------------------------------- JSON


def not_finite(sk: Skeleton, ell: Ellipsoid | None = None) -> str | None:
    """The name of the first field of the drawing with an inf or nan in it, else None."""
    fields = [("points", sk.points), ("axes", sk.axis_origin), ("axes", sk.axis_direction), ("frames", sk.frames)]
    if ell is not None:
        fields += [("ellipsoid", ell.center), ("ellipsoid", ell.sigma), ("ellipsoid", ell.directions)]
    return next((name for name, values in fields if not np.isfinite(values).all()), None)


def as_dict(chain: Chain, q, sk: Skeleton, i: int, ell: Ellipsoid | None = None, planar: bool = False) -> dict:
    """The ``draw --format json`` object of configuration ``i`` (schemas/draw.schema.json)."""
    data = {"robot": chain.name, "joints": chain.variables, "q": q, "points": sk.points[i],
            "axes": [{"joint": name, "type": t, "label": lab, "origin": sk.axis_origin[i, k],
                      "direction": sk.axis_direction[i, k]}
                     for k, (name, t, lab) in enumerate(zip(sk.joints, sk.types, sk.axis_labels))],
            "frames": [{"name": name, "T": sk.frames[i, k]} for k, name in enumerate(sk.frame_names)],
            "planar": planar}
    if ell is not None:
        data["ellipsoid"] = ell.as_dict(i)
    return data

