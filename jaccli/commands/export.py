"""jaccli export: the robot's chain as a chain-form robot file on stdout.

In: a loaded Chain; out: YAML text from :func:`jaccli.chainfile.export_yaml`.
"""

from __future__ import annotations

import click

from .options import Command, robot_options


@click.command(cls=Command)
@robot_options
def export(chain):
    """Write the robot's chain as a jaccli robot file (chain form) on stdout.

    The file loads without yourdfpy and gives the same numbers (to 1e-12) as the
    robot it came from: a URDF's chain from --base to --tip (fixed joints folded,
    axes normalised, mimic joints kept), or a DH file (each link transform kept as
    origin, axis 0 0 1 and post, so its link frames stay the DH frames). Angles in
    radians; convention: chain (see schemas/robot.schema.json).

    \b
    Examples:
      jaccli export tests/data/urdf/ur5.urdf --tip tool0 > ur5-chain.yaml
      jaccli export tests/data/urdf/panda.urdf --tip panda_hand > panda.yaml
      jaccli export puma560 | jaccli fk - -q 0,0,0,0,0,0
    """
    from ..chainfile import export_yaml

    click.echo(export_yaml(chain), nl=False)
