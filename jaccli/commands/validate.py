"""jaccli validate: check robot files against the schema and the DH rules.

In: file names; out: each problem with its place (or `valid`) on stdout, exit 1 if any.
"""

from __future__ import annotations

import sys

import click


@click.command()
@click.argument("files", nargs=-1, required=True)
@click.option("-p", "--param", "params", multiple=True, metavar="NAME=VALUE",
              help="Check each file with this parameter override, as other commands load it (repeatable; or -p L1=0.7,L2=0.3).")
@click.option("--json", "as_json", is_flag=True, help="Report as JSON.")
def validate(files, params, as_json):
    """Check robot files against the schema and the DH rules.

    Exit status 0 when every file is valid, 1 otherwise; every problem is listed
    with its place (file:line: joints[2].alpha: ...), schema problems first,
    those of -p overrides among the rules'.

    \b
    Examples:
      jaccli validate examples/*.yaml
      jaccli validate examples/planar-2r.yaml -p L1=0.5 --json
    """
    from ..robotfile import problems
    from .options import parse_params

    overrides = parse_params(params)
    results = {f: problems(f, overrides) for f in files}
    if as_json:
        from ..output import json_text

        click.echo(json_text({"files": [{"file": f, "valid": not p, "problems": p} for f, p in results.items()]}))
    else:
        for f, found in results.items():
            if found:
                for p in found:
                    click.echo(p)
            else:
                click.echo(f"{f}: valid")
    if any(results.values()):
        sys.exit(1)
