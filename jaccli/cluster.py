"""Sweeps too large for one machine: many configurations, in parts, on a Dask cluster.

A sweep of ``total`` configurations is cut into parts of ``count``; part ``k`` is made
from ``(seed, k)`` where it runs (:func:`configurations`: nothing large is sent to the
workers, and the numbers do not depend on which worker runs which part), computed in
one batched call (:func:`jaccli.kinematics.fk` or :func:`~jaccli.kinematics.jacobian`
on a (count, n) array) and written as one file, ``path.format(k)``: exactly what

    jaccli jacobian ROBOT --batch PART --format csv        # or fk, or --format json

writes for the same configurations (:func:`batch_text`, through jaccli's own batch
writer). :func:`sweep` is the whole recipe as a Dask bag; Dask (the ``cluster`` extra,
``pip install 'jaccli[cluster]'``) is imported only there. See docs/cluster.md.
"""

from __future__ import annotations

import io
import math
import os

import numpy as np

from .chain import PRISMATIC, Chain

COMMANDS = ("fk", "jacobian")


def configurations(chain: Chain, count: int, seed: int, part: int = 0) -> np.ndarray:
    """Part ``part`` of a sweep: ``count`` configurations (count, n), uniform in each
    variable's limits, or in [-π, π] (revolute) and [-1, 1] (prismatic) when it has none,
    from the random generator ``numpy.random.default_rng((seed, part))``: the same numbers
    on any machine for the same ``(seed, part)``, and independent streams for different
    parts."""
    low = np.array([j.limits[0] if j.limits else (-1.0 if j.type == PRISMATIC else -math.pi)
                    for j in chain.variable_joints])
    high = np.array([j.limits[1] if j.limits else (1.0 if j.type == PRISMATIC else math.pi)
                     for j in chain.variable_joints])
    return np.random.default_rng((seed, part)).uniform(low, high, (count, chain.dof))


def result(chain: Chain, Q: np.ndarray, command: str = "jacobian", frame: str = "base"):
    """The :class:`jaccli.output.Result` of ``jaccli fk`` (T, base -> tool) or ``jaccli
    jacobian [--frame FRAME]`` (J, rows [v; ω]) for the configurations ``Q`` (N, n)."""
    from .kinematics import forward, jacobian_from_pose
    from .output import T_COLS, T_ROWS, TWIST_ROWS, Field, Result

    if command not in COMMANDS:
        raise ValueError(f"command must be one of {', '.join(COMMANDS)}, not {command!r}")
    if frame not in ("base", "tool"):
        raise ValueError(f"frame must be base or tool, not {frame!r}")
    pose = forward(chain, Q)
    if command == "fk":
        return Result({"T": pose.T}, show=[Field("T", f"T: base -> tool ({chain.name})", "T", T_ROWS, T_COLS)])
    title = f"J ({frame} frame, rows [v; w] of the tool origin)"
    return Result({"J": jacobian_from_pose(chain, pose, frame)}, constants={"frame": frame},
                  show=[Field("J", title, "J", TWIST_ROWS, chain.variables)])


def batch_text(chain: Chain, Q: np.ndarray, command: str = "jacobian", fmt: str = "csv", frame: str = "base",
               header: bool = True) -> str:
    """What ``jaccli COMMAND ROBOT --batch FILE --format FMT`` writes when FILE holds the
    configurations ``Q`` (N, n), one per line: csv (a header, unless not ``header``, as
    ``--no-header``; then one row per configuration) or json (JSON Lines)."""
    from .streams import batch_writer

    if fmt not in ("csv", "json"):
        raise ValueError(f"fmt must be csv or json, not {fmt!r}")
    out = io.StringIO()
    writer = batch_writer(fmt, chain, out, header=header)
    if len(Q):
        writer.write(result(chain, Q, command, frame), Q, np.arange(1, len(Q) + 1))
    writer.close(lambda: result(chain, np.zeros((1, chain.dof)), command, frame))
    return out.getvalue()


def write_part(part: int, count: int, *, chain: Chain, seed: int, path: str, command: str = "jacobian",
               fmt: str = "csv", frame: str = "base", header: bool = True) -> int:
    """Part ``part`` of a sweep (:func:`configurations`) computed and written to the file
    ``path.format(part)`` (its folder made if need be) as :func:`batch_text`; returns
    ``count``. What a worker runs, once per part."""
    Q = configurations(chain, count, seed, part)
    text = batch_text(chain, Q, command, fmt, frame, header)
    name = path.format(part)
    os.makedirs(os.path.dirname(name) or ".", exist_ok=True)
    with open(name, "w", encoding="utf-8", newline="") as fh:
        fh.write(text)
    return count


def sweep(chain: Chain, total: int, count: int, path: str, seed: int = 0, command: str = "jacobian",
          fmt: str = "csv", frame: str = "base", header: bool = True):
    """A Dask bag of the ``ceil(total / count)`` parts of a sweep, one part per bag
    partition (the last part holds the rest); ``.compute()`` runs :func:`write_part` for
    each on the cluster of the current ``distributed.Client`` (or Dask's local scheduler)
    and returns the configurations written per part. ``path`` has one ``{}`` field for the
    part number (``"out/part-{:05d}.csv"``) and must be on a disk every worker writes to.
    The chain is sent to the workers (it pickles; a few kB), so they need no robot file."""
    import dask.bag as db

    if total < 0 or count < 1:
        raise ValueError("total must be >= 0 and count >= 1")
    parts = [(k, min(count, total - start)) for k, start in enumerate(range(0, total, count))]
    bag = db.from_sequence(parts, npartitions=max(1, len(parts)))
    return bag.starmap(write_part, chain=chain, seed=seed, path=path, command=command, fmt=fmt, frame=frame,
                       header=header)
