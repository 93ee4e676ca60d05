"""What the commands share: options, option types, the conventions epilog, stderr.

A command module under jaccli/commands/ stacks these decorators on its click command:
:func:`per_configuration` (ROBOT, -p, -q/--batch, --deg and the output options; the
function gets ``chain`` and ``Q`` (N, n) and returns a :class:`jaccli.output.Result`),
:func:`robot_options` + :func:`output_options` (ROBOT in, a Report out), and
:func:`symbolic_options` (--symbolic through :mod:`jaccli.symbolic`).
"""

from __future__ import annotations

import functools
import re
import sys

import click


CONVENTIONS = """\b
Conventions:
  twists     [v; w]: rows vx vy vz wx wy wz; v: velocity of the tool origin
  --frame    base: base axes (RTB jacob0, Pinocchio LOCAL_WORLD_ALIGNED)
             tool: tool axes (RTB jacobe, Pinocchio LOCAL)
  transform  T = base * A_1(q_1) ... A_n(q_n) * tool
  DH         standard: A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)
             modified (Craig):
             A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)
  units      radians and the file's length unit (metres for built-ins);
             --deg reads revolute values in degrees
  Euler ZYZ  R = Rz(phi) Ry(theta) Rz(psi); angles in (-pi, pi], first
             solution theta in [0, pi]; at sin(theta) = 0 only phi+-psi
             is fixed: phi = 0
  wrench     F = [f; n] the tool exerts on the environment, at the tool
             origin; tau = J^T F are the joint torques that hold it
  exit       0 success, 1 a check failed, 2 bad input or usage,
             74 output not written, 130/143 SIGINT/SIGTERM
"""


def stderr(message: str) -> None:
    click.echo(message, err=True)


# ---------------------------------------------------------------- option types


class Number(click.ParamType):
    """A float option: a finite number within ``[min, max]`` (ends open when told).

    click's ``FloatRange`` lets NaN through (every comparison with NaN is false) and
    takes ``inf``; every float option of jaccli uses this type instead, so ``--tol nan``
    or ``--duration inf`` is an error naming the option rather than a silently wrong
    answer. ``max`` keeps derived values finite where that matters (``--damping``
    squares its value).
    """

    name = "float"

    def __init__(self, min: float | None = None, max: float | None = None,
                 min_open: bool = False, max_open: bool = False):
        self.min, self.max, self.min_open, self.max_open = min, max, min_open, max_open

    def convert(self, value, param, ctx):
        import math

        try:
            x = float(value)
        except (TypeError, ValueError, OverflowError):
            self.fail(f"{value!r} is not a number", param, ctx)
        if math.isnan(x):
            self.fail("NaN is not a number; give a finite value", param, ctx)
        if math.isinf(x):
            self.fail(f"{value!r} is not finite; give a finite value{self._range()}", param, ctx)
        low = self.min is not None and (x < self.min or (self.min_open and x == self.min))
        high = self.max is not None and (x > self.max or (self.max_open and x == self.max))
        if low or high:
            self.fail(f"{x:g} is not in the range{self._range()}", param, ctx)
        return x

    def _range(self) -> str:
        if self.min is None and self.max is None:
            return ""
        lo = "" if self.min is None else f"{self.min:g} {'<' if self.min_open else '<='} "
        hi = "" if self.max is None else f" {'<' if self.max_open else '<='} {self.max:g}"
        return f" {lo}x{hi}"

    def __repr__(self) -> str:
        return f"Number({self.min}, {self.max})"


#: A random seed: numpy takes any integer >= 0 (a negative one is its ValueError).
SEED = click.IntRange(min=0)


# ---------------------------------------------------------------- shared options


def robot_arguments(f):
    """The click argument and options of :func:`robot_options`, without the loading:
    ``f`` gets ``robot``, ``params``, ``base``, ``tip`` and ``no_cache``."""
    f = click.option("--no-cache", is_flag=True,
                     help="Read the file, not its cached chain (URDF) or parsed data (YAML), and cache nothing "
                          "(also JACCLI_NO_CACHE=1; the cache is in $XDG_CACHE_HOME/jaccli or ~/.cache/jaccli).")(f)
    f = click.option("--tip", metavar="LINK",
                     help="URDF only: the chain's last link (default: the only leaf below --base).")(f)
    f = click.option("--base", metavar="LINK", help="URDF only: the chain's first link (default: the root).")(f)
    f = click.option("-p", "--param", "params", multiple=True, metavar="NAME=VALUE",
                     help="Override a parameter of the robot file (repeatable).")(f)
    return click.argument("robot")(f)


def robot_options(f):
    """ROBOT argument, ``-p/--param`` overrides, ``--base``/``--tip`` for URDFs and
    ``--no-cache``; ``f`` gets the loaded ``chain``."""

    @robot_arguments
    @functools.wraps(f)
    def wrapper(robot, params, base=None, tip=None, no_cache=False, **kw):
        return f(chain=load_robot(robot, params, base, tip, no_cache), **kw)

    return wrapper


def load_robot(robot, params=(), base=None, tip=None, no_cache=False, resolved=None):
    """The chain of a ROBOT argument (``-p`` items, ``--base``/``--tip``), its loading
    warnings written to stderr (``Warning: FILE: ...``). ``resolved``: its (text, label)
    when already read (:func:`jaccli.robotfile.resolve`)."""
    from ..robotfile import load, load_text

    overrides, use = parse_params(params), not no_cache
    chain = (load(robot, overrides, base=base, tip=tip, cache=use) if resolved is None
             else load_text(*resolved, overrides, base=base, tip=tip, cache=use))
    for warning in chain.warnings:
        stderr(f"Warning: {chain.source}: {warning}")
    return chain


def parse_params(params) -> dict[str, str]:
    """``-p NAME=VALUE`` items as {NAME: VALUE}."""
    from ..errors import InputError

    overrides = {}
    for item in params:
        key, sep, val = item.partition("=")
        if not sep or not key.strip():
            raise InputError(f"-p {item!r}: expected NAME=VALUE, e.g. -p L1=0.5")
        if key.strip() in overrides:
            raise InputError(f"-p {key.strip()}: given twice ({key.strip()}={overrides[key.strip()]} and "
                             f"{key.strip()}={val.strip()}); give each parameter once")
        overrides[key.strip()] = val.strip()
    return overrides


def row_options(f):
    """``--rows`` and ``--task``; the command receives ``rows``: a sorted list of indices
    (:func:`jaccli.rows.select`)."""
    from ..rows import TASKS, select

    @click.option("--rows", "rows_text", metavar="ROWS",
                  help="Rows of J to use, from vx,vy,vz,wx,wy,wz (e.g. --rows vx,vy).")
    @click.option("--task", type=click.Choice(list(TASKS)), default=None,
                  help="Row shorthand: full (all 6), position (vx,vy,vz), "
                       "orientation (wx,wy,wz), planar (vx,vy,wz).  [default: full]")
    @functools.wraps(f)
    def wrapper(rows_text, task, **kw):
        return f(rows=select(rows_text, task), **kw)

    return wrapper


def format_options(f):
    """The click options ``--format``, ``--json`` and ``--precision`` (no wrapper)."""
    f = click.option("--precision", type=click.IntRange(0, 17), default=6, show_default=True,
                     help="Decimals in table and latex output.")(f)
    f = click.option("--json", "as_json", is_flag=True, help="Shorthand for --format json.")(f)
    return click.option("--format", "fmt", type=click.Choice(["table", "json", "csv", "latex"]), default=None,
                        help="Output format.  [default: table; with --batch: json, JSON Lines]")(f)


def chosen_format(fmt, as_json, batch: bool = False) -> str:
    """--json, else --format, else the default: JSON Lines for a batch, a table otherwise
    (a table per line of a long batch is slow to make and hard to use)."""
    if as_json:
        return "json"
    return fmt or ("json" if batch else "table")


def output_options(f):
    """``--format``, ``--json`` and ``--precision``; the command returns a Report."""

    @format_options
    @functools.wraps(f)
    def wrapper(fmt, as_json, precision, **kw):
        from ..output import write

        report = f(**kw)
        write(report, chosen_format(fmt, as_json), precision)
        if report.status:
            sys.exit(report.status)

    return wrapper


BATCH_HELP = """\b
Batch (--batch FILE, '-' for stdin): one configuration per line, as
  for -q (comma-separated, or whitespace-separated when a line has no
  comma), or a JSON array/object per line; NAME=VALUE pairs too; --deg
  applies; blank lines, # comments and a first line of joint names are
  skipped. Read, computed and written in chunks.
  The default format is json: JSON Lines, each line the single-configuration
  --json object. --format csv: a header (joint names, then e.g. J_vx_q1) and
  one row per line; joint values in radians and lengths; full double
  precision in both. table/latex: each configuration as on its own, a
  blank line between.
  A bad line stops with 'Error: line N: ...' (exit 2) after the lines
  before it; --keep-going reports and skips bad lines, exit 1 at the end
  if any. --no-header leaves out the csv header (see docs/batch.md for
  GNU parallel). Warnings name the input line ('Warning: line N: ...'). With
  stderr on a terminal and stdout not, a run longer than 2 s shows a
  progress line (lines done, rate) on stderr.
"""


def per_configuration(f):
    """A command computed per configuration: ROBOT, ``-p``, ``-q``/``--batch``, ``--deg`` and output.

    ``f(chain, Q, **options)`` gets ``Q`` of shape (N, n) (radians, lengths) and returns
    a :class:`jaccli.output.Result` with one entry per row of ``Q``. With ``-q`` N is 1
    and the Report of that configuration is written; with ``--batch`` the input is fed
    through ``f`` in chunks (:func:`jaccli.batch.run`) and written as it goes.
    """

    @robot_options
    @click.option("-q", "q_text", metavar="VALUES",
                  help="Joint values in chain order, comma-separated (or NAME=VALUE,...). "
                       "Expressions allowed: pi/2, 90deg, 0.1+0.05.")
    @click.option("--deg", is_flag=True, help="Revolute values are degrees (prismatic are lengths).")
    @click.option("--batch", "batch", metavar="FILE",
                  help="Many configurations, one per line ('-' for stdin); see Batch below.")
    @click.option("--keep-going", is_flag=True, help="With --batch: skip bad lines (exit 1) instead of stopping.")
    @click.option("--no-header", is_flag=True,
                  help="With --batch --format csv: rows only, no header line (to join the outputs of "
                       "parallel runs).")
    @format_options
    @functools.wraps(f)
    def wrapper(chain, q_text, deg, batch, keep_going, fmt, as_json, precision, no_header=False, **kw):
        from ..errors import InputError

        fmt = chosen_format(fmt, as_json, batch is not None)
        if no_header and (batch is None or fmt != "csv"):
            raise InputError("--no-header goes with --batch FILE --format csv")
        if batch is None:
            from ..inputs import limit_warnings, parse_q
            from ..output import write

            if keep_going:
                raise InputError("--keep-going goes with --batch FILE")
            q = parse_q(q_text, chain, deg)
            for warning in limit_warnings(chain, q):
                stderr(f"Warning: {warning}")
            result = finite(f(chain=chain, Q=q[None, :], **kw))
            for _, message, _ in result.warnings:
                stderr(f"Warning: {message}")
            write(result.report(0, chain, q), fmt, precision)
            if any(failed for _, _, failed in result.warnings):
                sys.exit(1)
            return
        if q_text is not None:
            raise InputError("give the configuration with -q or many with --batch FILE, not both")
        from ..batch import run
        from .progress import Progress

        progress = Progress("configurations", unit="lines", enabled=sys.stderr.isatty() and not sys.stdout.isatty())
        status = run(chain, batch, deg, lambda Q: finite(f(chain=chain, Q=Q, **kw)), fmt, precision,
                     keep_going, err=stderr, progress=progress, header=not no_header)
        if status:
            sys.exit(status)

    wrapper.per_configuration = True  # lets tests find every such command
    if wrapper.__doc__ is not None:
        import inspect  # already loaded by click

        wrapper.__doc__ = inspect.cleandoc(wrapper.__doc__) + "\n\n" + BATCH_HELP
    return wrapper


#: Result fields where a non-finite value is an answer: the condition number of a singular
#: J (inf in velocity, NaN "undefined" in singular.measures). Anywhere else inf or nan
#: means the inputs overflowed the arithmetic.
MAY_BE_INFINITE = {"condition_number"}


def finite(result):
    """``result`` (a :class:`jaccli.output.Result`) if its numbers are answers; else an
    InputError naming the field and the inputs given (a twist of ``null`` is no answer).

    Checked on the values themselves, not on numpy's floating-point flags: ``1e308 *
    1 + 1e308 * 1`` overflows to inf without raising one. Fields in
    :data:`MAY_BE_INFINITE` are not checked. In ``--batch`` the error refuses that line.
    """
    import numpy as np

    for name, values in result.fields.items():
        if name in MAY_BE_INFINITE or not isinstance(values, np.ndarray) or values.dtype.kind != "f":
            continue
        if not np.isfinite(values).all():
            from ..errors import InputError

            ctx = click.get_current_context(silent=True)
            given = ["-q"]
            if ctx is not None:
                given += [p.opts[0] for p in ctx.command.params
                          if isinstance(p, click.Option) and p.opts[0] not in ("-q", "--batch")
                          and isinstance(ctx.params.get(p.name), (str, tuple))
                          and ctx.get_parameter_source(p.name) == click.core.ParameterSource.COMMANDLINE]
            raise InputError(f"{name} is not finite (inf or nan): the arithmetic overflows with these inputs "
                             f"({', '.join(given)}); give values of a sensible size")
    return result


def symbolic_options(builder):
    """``--symbolic`` and ``--short`` on a command decorated with :func:`per_configuration`.

    With --symbolic the command takes another path: the robot's exact model
    (:func:`jaccli.symbolic.load`), ``-q`` optional (given values are substituted
    exactly, ``-q q2=0`` fixes some joints), and ``builder(model, fmt, short, **options)``
    (the command module's ``*_report``, e.g. :func:`jaccli.commands.fk.fk_report`) makes
    the Report of closed forms. The builder takes the command's options it has a closed
    form for (by name); any other option given is an error.
    """

    def decorate(f):
        @click.option("--symbolic", is_flag=True,
                      help="Closed form in the joint variables and the file's parameters, for a DH file (needs sympy: "
                           "pip install 'jaccli[symbolic]'); -q then optional, its values substituted.")
        @click.option("--short", is_flag=True, help="With --symbolic: write s1, c12 for sin q1, cos(q1+q2).")
        @click.option("--force", is_flag=True,
                      help="With --symbolic: run on a chain of more than 12 joints (the closed forms double with "
                           "every joint: pages of output, half a minute at 16 joints).")
        @functools.wraps(f)
        def wrapper(symbolic, short, force, **kw):
            from ..errors import InputError

            if not symbolic:
                if short or force:
                    raise InputError(f"{'--short' if short else '--force'} goes with --symbolic")
                return f(**kw)
            from .. import symbolic as sym
            from ..output import write

            model = sym.load(kw.pop("robot"), parse_params(kw.pop("params")))
            sym.check_size(model, force)
            q_text, deg = kw.pop("q_text"), kw.pop("deg")
            if q_text is not None:
                model = sym.substitute(model, sym.parse_q(q_text, model, deg))
            as_json, fmt, precision = kw.pop("as_json"), kw.pop("fmt"), kw.pop("precision")
            fmt = chosen_format(fmt, as_json)
            from .progress import Progress

            with Progress("symbolic", delay=1.0, count=False) as bar:
                if bar.enabled:  # a progress line on a terminal once it takes more than a second
                    sym.progress = lambda message: bar.update(what=f"symbolic {message}")
                try:
                    report = _symbolic_report(builder, model, fmt, short, kw)
                finally:
                    sym.progress = None
            write(report, fmt, precision)

        return wrapper

    return decorate


def _symbolic_report(builder, model, fmt, short, kw):
    """The Report of ``builder``; options it has no closed form for are errors."""
    import inspect

    from ..errors import InputError

    accepted = inspect.signature(builder).parameters
    ctx = click.get_current_context()
    flags = {p.name: p.opts[0] for p in ctx.command.params}
    for name in kw:
        source = ctx.get_parameter_source(name)
        if name not in accepted and source not in (None, click.core.ParameterSource.DEFAULT):
            raise InputError(f"{flags.get(name, name)} does not combine with --symbolic")
    return builder(model, fmt, short, **{k: v for k, v in kw.items() if k in accepted})


_NUMBER_START = re.compile(r"^-[\d.(]|^-(pi|e)\b")


class VectorOptionCommand(click.Command):
    """A command whose ``--gravity`` takes an optional vector that may start with ``-``.

    click reads ``--gravity -9.81,0,0`` (and even ``--gravity=-9.81,0,0``) as an option
    ``-9`` when the option's value is optional; a value that starts like a number is
    passed on with a leading space, which the vector parser ignores.
    """

    optional_vectors = ("--gravity",)

    def parse_args(self, ctx, args):
        fixed = []
        for arg in args:
            name, eq, val = arg.partition("=")
            if eq and name in self.optional_vectors and _NUMBER_START.match(val):
                fixed += [name, " " + val]
            elif fixed and fixed[-1] in self.optional_vectors and _NUMBER_START.match(arg):
                fixed.append(" " + arg)
            else:
                fixed.append(arg)
        return super().parse_args(ctx, fixed)


#: LAMBDA^2 must stay a finite float (1e155^2 overflows), and any LAMBDA far above the
#: singular values already gives rates of about sigma / LAMBDA^2, i.e. none.
MAX_DAMPING = 1e150

DAMPING = click.option("--damping", type=Number(0, MAX_DAMPING, min_open=True), metavar="LAMBDA",
                        help="Damped least squares q = J^T (J J^T + LAMBDA^2 I)^-1 xi instead of "
                             "the inverse / pseudo-inverse (finite rates at a singularity).")
