r"""The target pose of inverse kinematics from its written forms: one parser for ``jaccli ik``
(``--T``, ``--xyz`` with ``--rpy``/``--zyz``/``--quat``, ``--batch`` lines) and for the ik
questions of ``jaccli grade`` (``T``, ``xyz`` with ``rpy``/``zyz``/``quat``).

In: the texts of the forms given (comma-separated expressions, as ``-q``), whether angles
are degrees, whether an angular row is matched. Out: a rigid transform (4, 4), or an
InputError that names the form (``--T`` on the command line, ``T`` in an assignment).

* ``T``: 16 values, the 4×4 transform base → tool row by row. Its 3×3 part must be a
  rotation within :data:`jaccli.euler.ORTHO_TOL` (as euler-zyz); one that is only that
  close is replaced by the nearest rotation, so a matrix printed to 6 decimals can be
  given back. The last row must be 0 0 0 1.
* ``xyz`` (position, length units) with one orientation:

  * ``rpy`` (r, p, y) as URDF: :math:`R = R_z(y) R_y(p) R_x(r)`;
  * ``zyz`` (φ, θ, ψ): :math:`R = R_z(φ) R_y(θ) R_z(ψ)`;
  * ``quat`` (w, x, y, z), scalar first (as ``fk --orientation quat`` writes it), any
    non-zero length (normalised): :func:`jaccli.transforms.quaternion_matrix`;

  or ``xyz`` alone (R = I, unused) when no angular row is matched.
"""

from __future__ import annotations

import numpy as np

from .transforms import homogeneous

WHOLE = ("T", "xyz")  # forms that give the target on their own (xyz with an orientation)
ORIENTATIONS = ("rpy", "zyz", "quat")
FORMS = WHOLE + ORIENTATIONS


def option_name(form: str) -> str:
    """How ``jaccli ik`` names a form: ``--T``, ``--xyz``, ``--task``."""
    return f"--{form}"


def target_pose(texts: dict, deg: bool, angular: bool, name=option_name, others=(), alternatives: str = ""):
    """The target transform (4, 4) from ``texts`` (form → text, None or absent when not
    given): one source of the pose and at most one orientation, which goes with ``xyz``.

    ``name(form)`` is how messages name a form. ``others``: names of further sources of a
    whole pose that were given (``ik``'s ``-`` for fk's JSON on stdin), refused together
    with these; when one of them is the only source the result is None (the caller reads
    it). ``alternatives`` ends the message for no target at all."""
    from .errors import InputError
    from .inputs import parse_vector

    given = list(others) + [name(f) for f in WHOLE if texts.get(f) is not None]
    orientations = [name(f) for f in ORIENTATIONS if texts.get(f) is not None]
    forms = ", ".join(name(f) for f in ORIENTATIONS[:-1]) + f" or {name(ORIENTATIONS[-1])}"
    if len(given) > 1:
        raise InputError(f"give one target: {' and '.join(given)} were both given")
    if len(orientations) > 1:
        raise InputError(f"give one orientation: {' and '.join(orientations)} were both given")
    if not given:
        if orientations:
            raise InputError(f"{orientations[0]} needs {name('xyz')} (the position) to give the target")
        raise InputError(f"no target: give {name('T')} (16 values), {name('xyz')} with "
                         f"{'/'.join(name(f) for f in ORIENTATIONS)}{alternatives}")
    if given[0] != name("xyz") and orientations:
        raise InputError(f"{orientations[0]} goes with {name('xyz')}, not with {given[0]} (which has its own rotation)")
    if given[0] in others:
        return None
    if texts.get("T") is not None:
        return checked_transform(parse_vector(texts["T"], name("T")).reshape(-1), name("T"))
    xyz = parse_vector(texts["xyz"], name("xyz"), 3, ["x", "y", "z"])
    if not orientations:
        if angular:
            raise InputError(f"{name('xyz')} needs an orientation ({forms}) for the angular rows; "
                             f"or match the position only with {name('task')} position")
        return homogeneous(np.eye(3), xyz)
    if texts.get("quat") is not None:
        return homogeneous(quaternion(parse_vector(texts["quat"], name("quat"), 4, ["w", "x", "y", "z"]),
                                      name("quat")), xyz)
    kind = "rpy" if texts.get("rpy") is not None else "zyz"
    angles = parse_vector(texts[kind], name(kind), 3, None, angle_unit="deg" if deg else "rad")
    return homogeneous(angles_matrix(angles[None], kind, deg)[0], xyz)


def angles_matrix(angles: np.ndarray, kind: str, deg: bool) -> np.ndarray:
    """Rotations (N, 3, 3) from angle triples (N, 3): ``rpy`` (URDF) or ``zyz``."""
    from .euler import zyz_to_matrix
    from .transforms import rpy_matrix

    a = np.radians(angles) if deg else angles
    return rpy_matrix(a) if kind == "rpy" else zyz_to_matrix(a)


def quaternion(values: np.ndarray, where: str) -> np.ndarray:
    """The rotation (3, 3) of a quaternion (w, x, y, z), or an InputError naming ``where``."""
    from .errors import InputError
    from .transforms import quaternion_matrix

    values = np.asarray(values, dtype=float)
    big = float(np.max(np.abs(values))) if values.size else 0.0
    if np.isfinite(big) and big > 0:  # normalised anyway: scaled first, so 1e300 does not overflow
        values = values / big
    try:
        return quaternion_matrix(values)
    except ValueError as exc:
        raise InputError(f"{where}: {exc}") from None


def checked_transform(values: np.ndarray, where: str) -> np.ndarray:
    """16 values as a rigid transform (4, 4), or an InputError naming ``where``."""
    from .errors import InputError

    if len(values) != 16:
        raise InputError(f"{where}: expected 16 values (a 4x4 matrix row by row), got {len(values)}")
    return checked_transforms(np.asarray(values, dtype=float).reshape(1, 4, 4), [where])[0]


def checked_transforms(T: np.ndarray, wheres: list) -> np.ndarray:
    """Transforms (N, 4, 4) checked to be rigid, or an InputError naming the first bad one.

    The rotation must be one within 1e-6 (as euler-zyz); one that is only that close is
    replaced by the nearest rotation, so that a printed matrix (6 decimals) can be used."""
    from .errors import InputError
    from .euler import ORTHO_TOL, is_rotation, nearest_rotation, rotation_error

    T = np.array(T, dtype=float)
    finite = np.isfinite(T).all(axis=(1, 2))
    last = finite & (np.abs(T[:, 3] - [0, 0, 0, 1]).max(axis=1) <= 1e-9)
    rotation = last & is_rotation(np.where(last[:, None, None], T[:, :3, :3], np.eye(3)))
    if not rotation.all():
        k = int(np.argmin(rotation))
        where = wheres[k]
        if not finite[k]:
            raise InputError(f"{where}: every entry must be a finite number")
        if not last[k]:
            raise InputError(f"{where}: the last row of a transform must be 0 0 0 1, got "
                             f"{' '.join(f'{v:g}' for v in T[k, 3])}")
        off, det = rotation_error(T[k, :3, :3])
        raise InputError(f"{where}: the 3x3 part is not a rotation (|R^T R - I| = {off:.3g}, det R = {det:.6g}; "
                         f"each must be within {ORTHO_TOL:g})")
    T[:, :3, :3] = nearest_rotation(T[:, :3, :3])
    T[:, 3] = [0.0, 0.0, 0.0, 1.0]
    return T
