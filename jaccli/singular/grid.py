"""A map of σ_min (or |det J_s|) over two joints, and its picture.

In: a chain, a configuration ``q0`` for the other joints, the two joints, the rows and the
number of steps. Out: a :class:`GridMap` (values over the grid, where it is singular),
the lines along which the whole map is singular (:func:`zero_lines`), and a PNG
(:func:`plot_map`, matplotlib imported there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..chain import REVOLUTE, Chain
from ..rows import names as row_names
from .measure import DEFAULT_TOL, joint_ranges, row_indices, selected_jacobian


# ---------------------------------------------------------------- grid map


@dataclass
class GridMap:
    """σ_k (``measure = "sigma_min"``) or |det J_s| (``"abs_det"``, square selection) over
    a grid: ``values[b, a]`` at ``q[joints[0]] = x[a]``, ``q[joints[1]] = y[b]``, the other
    joints at ``q0``."""

    joints: list[str]
    x: np.ndarray
    y: np.ndarray
    values: np.ndarray
    measure: str
    rows: list[str]
    q0: np.ndarray
    singular: np.ndarray  # (len(y), len(x)) bool: σ_k ≤ tol · σ_1 there


def grid_map(chain: Chain, q0, i: int, j: int, rows=range(6), frame: str = "base", steps: int = 181,
             tol: float = DEFAULT_TOL) -> GridMap:
    """The map of :class:`GridMap` over ``steps`` × ``steps`` points, each joint over its
    :func:`joint_ranges` (limits, or [−π, π] for a revolute joint without), ends included."""
    rows = row_indices(rows)
    lo, hi, _ = joint_ranges(chain)
    x = np.linspace(lo[i], hi[i], steps)
    y = np.linspace(lo[j], hi[j], steps)
    X, Y = np.meshgrid(x, y)
    Q = np.tile(np.asarray(q0, dtype=float), (X.size, 1))
    Q[:, i], Q[:, j] = X.ravel(), Y.ravel()
    J = selected_jacobian(chain, Q, rows, frame)
    S = np.linalg.svd(J, compute_uv=False)
    if J.shape[1] == J.shape[2]:
        values, measure = np.abs(np.linalg.det(J)), "abs_det"
    else:
        values, measure = S[:, -1], "sigma_min"
    return GridMap([chain.variables[i], chain.variables[j]], x, y, values.reshape(X.shape), measure,
                   row_names(rows), np.asarray(q0, dtype=float),
                   (S[:, -1] <= tol * S[:, 0]).reshape(X.shape))


def zero_lines(gm: GridMap) -> tuple[list[float], list[float]]:
    """Grid values of x (and of y) along which the whole map is singular."""
    return [float(v) for v in gm.x[gm.singular.all(axis=0)]], [float(v) for v in gm.y[gm.singular.all(axis=1)]]


def plot_map(gm: GridMap, chain: Chain, path: str, title: str) -> None:
    """Draw ``gm`` as a colour map (revolute axes in degrees) into the PNG ``path``.

    Dark is small: singular configurations show as dark lines or curves.
    """
    from ..plotting import pyplot

    plt = pyplot()
    idx = [chain.variables.index(name) for name in gm.joints]
    scale = [math.degrees(1) if chain.variable_joints[k].type == REVOLUTE else 1.0 for k in idx]
    unit = ["°" if s != 1.0 else "" for s in scale]
    fig, ax = plt.subplots(figsize=(6.4, 5.2), dpi=100)
    mesh = ax.pcolormesh(gm.x * scale[0], gm.y * scale[1], gm.values, shading="nearest", cmap="viridis")
    label = "|det J|" if gm.measure == "abs_det" else "σ_min of J"
    fig.colorbar(mesh, ax=ax, label=f"{label} (rows {', '.join(gm.rows)})")
    if gm.values.max() > 0 and gm.values.min() < 0.02 * gm.values.max():
        ax.contour(gm.x * scale[0], gm.y * scale[1], gm.values, levels=[0.02 * gm.values.max()],
                   colors="white", linewidths=0.8)
    ax.set_xlabel(f"{gm.joints[0]}{' (' + unit[0] + ')' if unit[0] else ''}")
    ax.set_ylabel(f"{gm.joints[1]}{' (' + unit[1] + ')' if unit[1] else ''}")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, format="png")
    plt.close(fig)
