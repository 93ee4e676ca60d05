"""A map of σ_min (or |det J_s|) over two joints, and its picture.

In: a chain, a configuration ``q0`` for the other joints, the two joints, the rows and the
number of steps. Out: a :class:`GridMap` (values over the grid, where it is singular),
the lines along which the whole map is singular (:func:`zero_lines`), where det J_s
changes sign between neighbouring grid points (whole lines: :func:`between_lines`;
the rest: :func:`sign_changes`, :func:`det_zero_curves`), and a PNG of all of it (:func:`plot_map`, matplotlib imported
there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..chain import REVOLUTE, Chain
from ..rows import names as row_names
from .measure import DEFAULT_TOL, chunk_rows, joint_ranges, row_indices, selected_jacobian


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
    det: np.ndarray | None = None  # (len(y), len(x)) signed det J_s (square selection), else None
    relative_tolerance: float = DEFAULT_TOL


def grid_map(chain: Chain, q0, i: int, j: int, rows=range(6), frame: str = "base", steps: int = 181,
             tol: float = DEFAULT_TOL) -> GridMap:
    """The map of :class:`GridMap` over ``steps`` × ``steps`` points, each joint over its
    :func:`joint_ranges` (limits, or [−π, π] for a revolute joint without), ends included;
    computed in chunks of :func:`chunk_rows` configurations, so memory stays bounded
    however many joints and points."""
    rows = row_indices(rows)
    lo, hi, _ = joint_ranges(chain)
    x = np.linspace(lo[i], hi[i], steps)
    y = np.linspace(lo[j], hi[j], steps)
    X, Y = np.meshgrid(x, y)
    xs, ys = X.ravel(), Y.ravel()
    square = len(rows) == chain.dof
    smallest, signed, singular = np.empty(xs.size), np.empty(xs.size), np.empty(xs.size, dtype=bool)
    step = chunk_rows(chain)
    for start in range(0, xs.size, step):
        part = slice(start, start + step)
        Q = np.tile(np.asarray(q0, dtype=float), (len(xs[part]), 1))
        Q[:, i], Q[:, j] = xs[part], ys[part]
        J = selected_jacobian(chain, Q, rows, frame)
        S = np.linalg.svd(J, compute_uv=False)
        smallest[part] = S[:, -1]
        singular[part] = S[:, -1] <= tol * S[:, 0]
        if square:
            signed[part] = np.linalg.det(J)
    det = signed.reshape(X.shape) if square else None
    values, measure = (np.abs(det), "abs_det") if det is not None else (smallest.reshape(X.shape), "sigma_min")
    return GridMap([chain.variables[i], chain.variables[j]], x, y, values, measure,
                   row_names(rows), np.asarray(q0, dtype=float), singular.reshape(X.shape), det, tol)


def zero_lines(gm: GridMap) -> tuple[list[float], list[float]]:
    """Grid values of x (and of y) along which the whole map is singular."""
    return [float(v) for v in gm.x[gm.singular.all(axis=0)]], [float(v) for v in gm.y[gm.singular.all(axis=1)]]




def _det_between(gm: GridMap) -> np.ndarray | None:
    """The signed det J_s with the singular grid points left out (NaN), or None when J_s is
    not square."""
    return None if gm.det is None else np.where(gm.singular, np.nan, gm.det)


def _bands(gm: GridMap, axis: str) -> list[tuple[int, float, np.ndarray]]:
    """Whole singular lines between two grid values of ``axis`` ("x" or "y"): ``(b, v,
    along)`` for each pair of neighbouring values b, b + 1 between which det J_s changes
    sign all along the other axis: at nine in ten of the points where neither is singular
    (the rest: where another singular curve crosses the band), and these at least half of
    all. ``v``: the median of the roots interpolated linearly between the two values,
    ``t_b + h d_b / (d_b − d_{b+1})``, within the band (a singular set that stays
    within one step of a line is drawn as that line); ``along``: bool over the other
    axis, where det J_s changes sign across the band."""
    d = _det_between(gm)
    if d is None:
        return []
    D, t = (d, gm.y) if axis == "y" else (d.T, gm.x)
    d0, d1 = D[:-1], D[1:]
    valid = np.isfinite(d0) & np.isfinite(d1)
    change = d0 * d1 < 0  # False where NaN
    enough = np.maximum(0.9 * valid.sum(axis=1), max(2, D.shape[1] / 2))
    out = []
    for b in np.nonzero(change.sum(axis=1) >= enough)[0]:
        h, c = t[b + 1] - t[b], change[b]
        r = float(np.median(t[b] + h * d0[b, c] / (d0[b, c] - d1[b, c])))
        out.append((int(b), 0.0 if abs(r) < 1e-6 * abs(h) else r, c))
    return out


def between_lines(gm: GridMap) -> tuple[list[float], list[float]]:
    """Values of x (and of y) between grid values along which det J_s = 0 across the whole
    map: det J_s changes sign there all along the other axis (:func:`_bands`); approximate
    (linear interpolation between two grid values). Empty when J_s is not square."""
    return [v for _, v, _ in _bands(gm, "x")], [v for _, v, _ in _bands(gm, "y")]


def sign_changes(gm: GridMap) -> int:
    """How many pairs of neighbouring grid points (along x or along y), neither of them
    singular, have det J_s of opposite signs, besides those across the whole lines of
    :func:`between_lines`. det J_s is continuous, so it is 0 somewhere between each such
    pair: a singular curve passes between the grid points there, which the tolerance test
    at the points themselves cannot see. 0 when J_s is not square (σ_k has no sign)."""
    d = _det_between(gm)
    if d is None:
        return 0
    s = np.sign(d)  # NaN at singular points: NaN products are not < 0
    across_x, across_y = s[:, 1:] * s[:, :-1] < 0, s[1:] * s[:-1] < 0
    for b, _, along in _bands(gm, "x"):
        across_x[along, b] = False
    for b, _, along in _bands(gm, "y"):
        across_y[b, along] = False
    return int(across_x.sum() + across_y.sum())


def det_zero_curves(gm: GridMap) -> list[np.ndarray]:
    """The curves det J_s = 0 between grid points, besides the lines of
    :func:`between_lines`: level 0 of the signed det, interpolated linearly on each grid
    cell whose four corners are not singular (contourpy, matplotlib's own contouring:
    marching squares), the points strictly inside a band of a between-line left out. Each
    curve is (M, 2) of (x, y) in the joints' own units (rad, length); it lies within a
    cell of a sign change of :func:`sign_changes`. [] when J_s is not square."""
    d = _det_between(gm)
    if d is None or not sign_changes(gm):
        return []
    import contourpy  # matplotlib's dependency: only on the --plot path

    lines = contourpy.contour_generator(gm.x, gm.y, np.ma.masked_invalid(d),
                                        line_type=contourpy.LineType.Separate).lines(0.0)
    out = []
    for c in map(np.asarray, lines):
        inside = np.zeros(len(c), dtype=bool)
        for col, t in ((0, gm.x), (1, gm.y)):
            for b, _, _ in _bands(gm, "xy"[col]):
                lo, hi = sorted((t[b], t[b + 1]))
                inside |= (c[:, col] > lo) & (c[:, col] < hi)
        runs = np.split(c, np.nonzero(np.diff(inside.astype(int)))[0] + 1)
        flags = np.split(inside, np.nonzero(np.diff(inside.astype(int)))[0] + 1)
        out += [r for r, f in zip(runs, flags) if not f[0] and len(r) > 1]
    return out


# ---------------------------------------------------------------- picture


def lines_text(chain: Chain, k: int, values, step: float, approximate: bool = False) -> str:
    """``q2 = 0°, ±180°``, ``d3 = 0``: the values of variable k along whole singular lines
    (values within a millionth of a step of 0 written as 0); ``q3 ≈ -87.31°`` (4 digits)
    when ``approximate``."""
    from .families import _angle_text

    revolute = chain.variable_joints[k].type == REVOLUTE
    if revolute:
        values = [(v + math.pi) % (2 * math.pi) - math.pi for v in values]
    texts = []
    for v in sorted(values, key=abs):
        v = 0.0 if abs(v) < 1e-6 * abs(step) else v
        if not revolute:
            texts.append(f"{v:.{4 if approximate else 6}g}")
        else:
            texts.append(f"{math.degrees(v):.4g}°" if approximate else _angle_text(v) if v else "0°")
    return f"{chain.variables[k]} {'≈' if approximate else '='} {', '.join(dict.fromkeys(texts))}"


SINGULAR_STYLE = {  # over viridis, dark where singular sets lie; outlined to show on the legend's white too
    "x": {"color": "#ff453a", "linestyle": "-", "linewidth": 2.0},  # whole lines of x = value
    "y": {"color": "#ff9f0a", "linestyle": "-", "linewidth": 2.0},
    "x between": {"color": "#ff453a", "linestyle": "--", "linewidth": 2.0},  # … between grid values
    "y between": {"color": "#ff9f0a", "linestyle": "--", "linewidth": 2.0},
    "det": {"color": "white", "linestyle": "-", "linewidth": 1.5},
    "points": {"color": "#ff2dc8", "marker": "o", "s": 20, "edgecolors": "black", "linewidths": 0.4},
}


def _outlined(style: dict) -> dict:
    from matplotlib import patheffects

    return {**style, "path_effects": [patheffects.Stroke(linewidth=style["linewidth"] + 1.2, foreground="black"),
                                      patheffects.Normal()]}


def map_figure(gm: GridMap, chain: Chain, title: str, length_unit: str | None = None):
    """The picture of ``gm``: the measure as a colour map with a labelled colour bar, and
    the singular set found on it, each part a labelled artist in the legend:

    * the whole lines of :func:`zero_lines` (every grid point on them singular), one legend
      entry per joint, ``q2 = 0°, ±180°``;
    * square J_s: the whole lines of :func:`between_lines`, ``q3 ≈ -87.31°``, dashed;
    * the other singular grid points (σ_k ≤ tol · σ_1), as dots;
    * square J_s: the other curves det J_s = 0 between grid points (:func:`det_zero_curves`).

    When none of these is found, or the whole grid is singular, the legend says so.
    Revolute axes in degrees, prismatic ones in ``length_unit`` (None: the file's).
    Returns the matplotlib Figure (matplotlib imported here).
    """
    from ..plotting import pyplot

    plt = pyplot()
    idx = [chain.variables.index(name) for name in gm.joints]
    revolute = [chain.variable_joints[k].type == REVOLUTE for k in idx]
    scale = [math.degrees(1) if r else 1.0 for r in revolute]
    unit = ["°" if r else length_unit or "file's length unit" for r in revolute]
    X, Y = gm.x * scale[0], gm.y * scale[1]
    fig, ax = plt.subplots(figsize=(6.4, 6.0), dpi=100, layout="constrained")
    mesh = ax.pcolormesh(X, Y, gm.values, shading="nearest", cmap="viridis")
    label = "|det J|" if gm.measure == "abs_det" else "σ_min of J"
    fig.colorbar(mesh, ax=ax, label=f"{label} (rows {', '.join(gm.rows)})")
    ax.set_xlabel(f"{gm.joints[0]} ({unit[0]})")
    ax.set_ylabel(f"{gm.joints[1]} ({unit[1]})")
    ax.set_title(title, fontsize=10)
    tol = f"σ_min ≤ {gm.relative_tolerance:g}·σ_1"
    handles = []
    if gm.singular.all():
        handles.append(ax.plot([], [], linestyle="none",
                               label=f"singular at every grid point ({tol}): the colours are rounding noise")[0])
    else:
        on_line = np.all(gm.singular, axis=0)[None, :] | np.all(gm.singular, axis=1)[:, None]
        lines = [(axis, k, vals, s, kind)
                 for kind, (zx, zy) in (("", zero_lines(gm)), (" between", between_lines(gm)))
                 for axis, k, vals, s in (("x", idx[0], zx, scale[0]), ("y", idx[1], zy, scale[1])) if vals]
        for axis, k, vals, s, kind in lines:
            ends = [Y[0], Y[-1]] if axis == "x" else [X[0], X[-1]]
            along = np.array([[v * s, v * s, np.nan] for v in vals]).ravel()
            across = np.tile(ends + [np.nan], len(vals))
            xs, ys = (along, across) if axis == "x" else (across, along)
            grid = gm.x if axis == "x" else gm.y
            label = lines_text(chain, k, vals, grid[1] - grid[0], approximate=bool(kind))
            label += " (singular along the whole line)" if not kind else " (between grid values: det J changes sign)"
            handles.append(ax.plot(xs[:-1], ys[:-1], **_outlined(SINGULAR_STYLE[axis + kind]), label=label)[0])
        rest = gm.singular & ~on_line
        if rest.any():
            b, a = np.nonzero(rest)
            what = "other singular grid points" if handles else "singular grid points"
            handles.append(ax.scatter(X[a], Y[b], **SINGULAR_STYLE["points"],
                                      label=f"{what} ({tol}): {int(rest.sum())}", zorder=3))
        curves = det_zero_curves(gm)
        if curves:
            xs = np.concatenate([np.vstack([c, [np.nan, np.nan]]) for c in curves])[:-1]
            handles.append(ax.plot(xs[:, 0] * scale[0], xs[:, 1] * scale[1], **_outlined(SINGULAR_STYLE["det"]),
                                   label=f"{'other curves ' if lines else ''}det J = 0 between grid points "
                                   "(det J changes sign)")[0])
        if not handles:
            why = f"{tol.replace('≤', '>')} at every grid point"
            if gm.det is not None:
                why += " and det J keeps its sign"
            handles.append(ax.plot([], [], linestyle="none", label=f"no singular set found on this grid: {why}")[0])
    ax.set_xlim(X[0] - (X[1] - X[0]) / 2, X[-1] + (X[-1] - X[-2]) / 2)
    ax.set_ylim(Y[0] - (Y[1] - Y[0]) / 2, Y[-1] + (Y[-1] - Y[-2]) / 2)
    fig.legend(handles=handles, loc="outside lower center", fontsize=8, ncol=1, frameon=False,
               handlelength=3)
    return fig


def plot_map(gm: GridMap, chain: Chain, path: str, title: str, length_unit: str | None = None) -> None:
    """Draw :func:`map_figure` into the PNG ``path``, replacing the file only when the
    picture is complete (:func:`jaccli.atomic.replacing`)."""
    from ..atomic import replacing
    from ..plotting import pyplot

    fig = map_figure(gm, chain, title, length_unit)
    try:
        with replacing(path, f"--plot {path}") as tmp:
            fig.savefig(tmp, format="png")
    finally:
        pyplot().close(fig)
