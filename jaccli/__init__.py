"""jaccli: a command-line calculator for robot manipulator kinematics.

The numeric core works on batches: see :mod:`jaccli.kinematics` (fk, Jacobian),
:mod:`jaccli.chain` (the chain every robot format compiles to) and
:mod:`jaccli.robotfile` (reading robot files). The CLI is :mod:`jaccli.cli` (the group) and
:mod:`jaccli.commands` (one module per command).
"""

__version__ = "0.2.0"
