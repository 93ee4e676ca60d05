"""jaccli export: the robot's chain as a chain-form robot file on stdout, or
(``--format urdf``) a xacro robot's expanded URDF.

In: a loaded Chain; out: YAML text from :func:`jaccli.chainfile.export_yaml`.
"""

from __future__ import annotations

import click

from .options import OUTPUT, Command, Option, load_robot, robot_arguments, xacro_options


@click.command(cls=Command)
@robot_arguments
@click.option("--format", "fmt", cls=Option, group=OUTPUT, type=click.Choice(["chain", "urdf"]), default="chain",
              show_default=True,
              help="chain: the chain as a jaccli robot file; urdf: the URDF a xacro robot expands to "
                   "(the whole document; a URDF is written as it is).")
def export(robot, params, base, tip, xacro_args, packages, xacro_env, no_cache, fmt):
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
      jaccli export examples/xacro/arm_description/urdf/arm.urdf.xacro \\
          --xacro-arg L1:=1 --format urdf > arm.urdf
    """
    from ..chainfile import export_yaml

    xacro = xacro_options(xacro_args, packages, xacro_env)
    if fmt == "urdf":
        return click.echo(_urdf(robot, params, base, tip, xacro), nl=False)
    click.echo(export_yaml(load_robot(robot, params, base, tip, no_cache, xacro=xacro)), nl=False)


def _urdf(robot, params, base, tip, xacro) -> str:
    """The URDF text of ``robot``: a xacro robot expanded (jaccli.xacrofile's rules), a URDF as it is."""
    from ..errors import InputError
    from ..robotfile import is_urdf, is_xacro, resolve, xacro_expand

    if base is not None or tip is not None or params:
        given = "--base" if base is not None else "--tip" if tip is not None else "-p"
        raise InputError(f"{given} does not combine with --format urdf, which writes the whole URDF")
    text, label = resolve(robot)
    if is_xacro(label, text):
        text = xacro_expand(text, label, xacro).pretty()
    elif not is_urdf(label, text):
        raise InputError(f"--format urdf: {label} is a jaccli robot file, not a URDF or a xacro file")
    elif xacro.given():
        raise InputError(f"{xacro.given()}: {label} is not a xacro file (a name ending in .xacro, "
                         "or XML with <xacro:...> elements)")
    return text if text.endswith("\n") else text + "\n"
