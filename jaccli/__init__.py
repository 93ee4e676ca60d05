"""jaccli: robot manipulator kinematics, as a Python library and a command line.

The library's front door (docs/python-api.md)::

    import jaccli

    chain = jaccli.load("puma560")              # a built-in name, a YAML robot file or a URDF
    T = jaccli.fk(chain, q)                     # (..., 4, 4) base -> tool
    J = jaccli.jacobian(chain, q)               # (..., 6, n), rows vx vy vz wx wy wz
    found = jaccli.ik.solve(chain, T)           # inverse kinematics of targets (N, 4, 4)

Every function takes ``q`` of shape (n,) or a batch (N, n). Bad input raises
:class:`InputError` (a :class:`JaccliError`), plain Python exceptions; the command line
(:mod:`jaccli.cli`, one module per command in :mod:`jaccli.commands`) is the only part
that imports click or rich. The names below are imported on first use (PEP 562), so
``import jaccli`` costs no more than the command's start-up.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from ._version import __version__

# name -> the module that defines it
_API = {
    "load": "robotfile",
    "Chain": "chain",
    "fk": "kinematics", "jacobian": "kinematics", "link_frames": "kinematics", "forward": "kinematics",
    "twist": "velocity", "joint_rates": "velocity",
    "jacobian_dot": "second_order", "tool_acceleration": "second_order", "hessian": "second_order",
    "manipulability_gradient": "second_order", "condition_number_gradient": "second_order",
    "joint_torques": "statics", "recursive_torques": "statics", "gravity_torques": "statics",
    "measures": "singular",
    "matrix_to_zyz": "euler", "zyz_to_matrix": "euler", "matrix_to_rpy": "orientation",
    "JaccliError": "errors", "InputError": "errors",
}
# modules reached as attributes: jaccli.ik.solve, jaccli.singular.search, ...
_MODULES = ("ik", "singular", "statics", "velocity", "euler", "orientation", "drawing", "symbolic", "second_order")

__all__ = ["__version__", *_API, *_MODULES]

if TYPE_CHECKING:
    from . import drawing, euler, ik, orientation, second_order, singular, statics, symbolic, velocity
    from .chain import Chain
    from .errors import InputError, JaccliError
    from .euler import matrix_to_zyz, zyz_to_matrix
    from .kinematics import fk, forward, jacobian, link_frames
    from .orientation import matrix_to_rpy
    from .robotfile import load
    from .second_order import (condition_number_gradient, hessian, jacobian_dot, manipulability_gradient,
                               tool_acceleration)
    from .singular import measures
    from .statics import gravity_torques, joint_torques, recursive_torques
    from .velocity import joint_rates, twist


def __getattr__(name: str):
    if name in _API:
        value = getattr(importlib.import_module(f"{__name__}.{_API[name]}"), name)
    elif name in _MODULES:
        value = importlib.import_module(f"{__name__}.{name}")
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
