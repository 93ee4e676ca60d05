"""One module per command: its click definition and its presentation (Report, notes, plots).

The shared options (the Robot, Configuration, Rows, Output and Symbolic parts of a
command's options object, the batch help) are in :mod:`jaccli.commands.options`; :mod:`jaccli.cli` registers each
command on the ``jaccli`` group. Modules here import only click and numpy at load time:
everything heavier is imported inside the command, on the path that needs it.

A new command ``NAME`` (see ``export.py`` for the smallest, ``fk.py`` for one computed per
configuration):

* ``jaccli/commands/NAME.py``: a docstring saying what comes in and what goes out;
  ``import click`` and ``from .options import ...``; the numeric module imported inside
  the function (``from ..kinematics import forward``);
* its options: a frozen dataclass inheriting the shared parts (``PerConfiguration``,
  ``Rows``, ``Symbolic``, or ``Robot`` + ``Output``), one field per option of its own
  (``frame: str = option("--frame", ..., group="Jacobian")``); adding an option is one
  field;
* ``@per_configuration(NameOptions, epilog=CONVENTIONS)`` on ``f(chain, Q, **named)``
  (gets ``Q`` (N, n) and the options it names, returns a Result), or
  ``@command(NameOptions, epilog=CONVENTIONS)`` on ``f(o)`` (gets the options object;
  ``o.chain()`` loads the robot, ``o.write(report)`` writes). A plain
  ``@click.command`` with ``@robot_options`` + ``@output_options`` still works;
* in ``jaccli/cli.py``: ``from .commands.NAME import NAME`` and NAME in the tuple passed to
  ``main.add_command``.
"""

from . import tables  # noqa: F401 - registers the table format in jaccli.output.WRITERS
