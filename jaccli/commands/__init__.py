"""One module per command: its click definition and its presentation (Report, notes, plots).

The shared options (robot_options, per_configuration, output and symbolic options, the
batch help) are in :mod:`jaccli.commands.options`; :mod:`jaccli.cli` registers each
command on the ``jaccli`` group. Modules here import only click and numpy at load time:
everything heavier is imported inside the command, on the path that needs it.

A new command ``NAME`` (see ``export.py`` for the smallest, ``fk.py`` for one computed per
configuration):

* ``jaccli/commands/NAME.py``: a docstring saying what comes in and what goes out;
  ``import click`` and ``from .options import ...``; the numeric module imported inside
  the function (``from ..kinematics import forward``);
* ``@click.command(epilog=CONVENTIONS)`` (``@click.command("two-words")`` for a name with a
  dash), then the shared decorators: ``@per_configuration`` (gets ``chain`` and ``Q`` (N, n),
  returns a Result) or ``@robot_options`` + ``@output_options`` (gets ``chain``, returns a
  Report);
* in ``jaccli/cli.py``: ``from .commands.NAME import NAME`` and NAME in the tuple passed to
  ``main.add_command``.
"""

from . import tables  # noqa: F401 - registers the table format in jaccli.output.WRITERS
