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
    those of -p overrides among the rules'; then the warnings loading the file
    gives (FILE: warning: ...), which do not change the exit status.

    \b
    Examples:
      jaccli validate examples/*.yaml
      jaccli validate examples/planar-2r.yaml -p L1=0.5 --json
    """
    from ..robotfile import problems
    from .options import parse_params

    overrides = parse_params(params)
    warned: dict[str, list[str]] = {f: [] for f in files}
    results = {f: problems(f, overrides, warned[f]) for f in files}
    if as_json:
        from ..output import json_text

        click.echo(json_text({"files": [{"file": f, "valid": not p, "problems": p, "warnings": warned[f]}
                                        for f, p in results.items()]}))
    else:
        for f, found in results.items():
            for p in found:
                click.echo(p)
            for w in warned[f]:
                click.echo(f"{f}: warning: {w}")
            if not found:
                click.echo(f"{f}: valid" + (f" ({len(warned[f])} warning{'s' * (len(warned[f]) != 1)})"
                                            if warned[f] else ""))
    if any(results.values()):
        sys.exit(1)
