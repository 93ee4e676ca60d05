"""`jaccli singularities --grid … --plot`: the picture draws the singular set, labelled.

The figure is taken from the command itself (``Figure.savefig`` is watched) and read as
matplotlib artists: the legend's entries, the coordinates of every line and point drawn.
Oracles are closed forms written out here, never the program's own numbers:

* the lecture's 2-link arm: det J_v = L1 L2 sin q2 (L1 = L2 = 1), singular on q2 = 0, ±180°;
* the spherical RRP arm of examples/spherical-rrp.yaml (standard DH: d1 = 0.4,
  α1 = −90°; α2 = 90°; d3 prismatic), whose wrist centre is o = (c1 s2 d3, s1 s2 d3,
  d1 + c2 d3): |det J_v| = d3² |sin q2|, singular on d3 = 0 and on q2 = 0, ±180°;
* the planar 3R with rows vx, vy: rank 1 only with every link on one line, q2, q3 ∈ {0, ±180°};
* Corke's Puma 560 (a2 = d4 = 0.4318, a3 = 0.0203): the elbow d4 cos q3 + a3 sin q3 = 0 and
  the shoulder a2 cos q2 + a3 cos(q2+q3) − d4 sin(q2+q3) = 0, between grid points.
"""

import math
import pathlib

import numpy as np
import pytest

from test_startup import modules_loaded

matplotlib = pytest.importorskip("matplotlib")

A2, A3, D4 = 0.4318, 0.0203, 0.4318

RRP = str(pathlib.Path(__file__).resolve().parents[1] / "examples" / "spherical-rrp.yaml")


@pytest.fixture
def plot(run, tmp_path, monkeypatch):
    """plot(*args) -> (CLI result, the Figure the command saved into its --plot file)."""
    from matplotlib.figure import Figure

    saved = []
    original = Figure.savefig

    def savefig(self, *a, **kw):
        saved.append(self)
        return original(self, *a, **kw)

    monkeypatch.setattr(Figure, "savefig", savefig)

    def _plot(*args):
        png = tmp_path / "map.png"
        res = run("singularities", *args, "--plot", png)
        assert res.exit_code == 0, res.stderr
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and len(saved) == 1
        return res, saved.pop()

    return _plot


def drawn(fig):
    """{legend text: the artist it names} and the map's axes."""
    ax = fig.axes[0]
    (legend,) = fig.legends
    artists = {a.get_label(): a for a in [*ax.get_lines(), *ax.collections]}
    entries = [t.get_text() for t in legend.get_texts()]
    return {e: artists[e] for e in entries}, ax


def points(artist) -> np.ndarray:
    """(M, 2) drawn coordinates (axis units) of a line or of scattered points, NaN breaks left out."""
    xy = artist.get_offsets() if hasattr(artist, "get_offsets") else artist.get_xydata()
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    return xy[np.isfinite(xy).all(axis=1)]


def entry(entries, start):
    (label,) = [e for e in entries if e.startswith(start)]
    return label, entries[label]


def no_contours(ax):
    """The old plot's unlabelled contour at 2% of the maximum is gone: besides the map,
    only labelled artists are drawn."""
    from matplotlib.collections import QuadMesh
    from matplotlib.contour import ContourSet

    assert not any(isinstance(c, ContourSet) for c in ax.collections)
    assert sum(isinstance(c, QuadMesh) for c in ax.collections) == 1
    assert all(not a.get_label().startswith("_") for a in [*ax.get_lines(), *ax.collections]
               if not isinstance(a, QuadMesh))


def test_planar_2r_draws_q2_lines_where_det_is_zero(plot):
    res, fig = plot("planar-2r", "--rows", "vx,vy", "--grid", "q1,q2", "--steps", "37")
    entries, ax = drawn(fig)
    step = 10.0  # degrees: 37 points over 360°
    label, line = entry(entries, "q2 = ")
    assert label.startswith("q2 = 0°, ±180°")
    assert list(entries) == [label]  # nothing else is singular
    xy = points(line)
    assert len(xy) == 6  # three lines q2 = -180°, 0, 180°, each across the whole q1 range
    assert sorted(set(np.round(xy[:, 1], 9))) == [-180, 0, 180]
    assert xy[:, 0].min() == pytest.approx(-180) and xy[:, 0].max() == pytest.approx(180)
    # where the lecture's det J = L1 L2 sin q2 is 0, to within a grid step, and nowhere else
    assert (np.abs(np.sin(np.radians(xy[:, 1]))) < math.sin(math.radians(step / 2))).all()
    no_contours(ax)
    assert ax.get_xlabel() == "q1 (°)" and ax.get_ylabel() == "q2 (°)"
    assert fig.axes[1].get_ylabel() == "|det J| (rows vx, vy)"  # the colour bar
    assert "Singular on the whole lines q2 = 0 and q2 = ±180°." in res.stdout


def test_planar_2r_line_between_grid_points(plot):
    """With an even number of steps q2 = 0 is no grid point; det J = sin q2 changes sign
    across it all along q1: a whole line between grid values, named and drawn within a
    grid step of q2 = 0."""
    res, fig = plot("planar-2r", "--rows", "vx,vy", "--grid", "q1,q2", "--steps", "40")
    entries, ax = drawn(fig)
    step = 360 / 39
    _, edges = entry(entries, "q2 = ±180° (singular along the whole line)")
    assert set(np.round(points(edges)[:, 1], 9)) == {-180, 180}
    _, between = entry(entries, "q2 ≈ 0° (between grid values")
    xy = points(between)
    assert np.abs(xy[:, 1]).max() < step / 2
    assert xy[:, 0].min() == pytest.approx(-180) and xy[:, 0].max() == pytest.approx(180)
    assert len(entries) == 2
    no_contours(ax)
    assert "Singular on the whole line q2 ≈ 0°, between grid values (det J changes sign across it)." in res.stdout
    assert "det J changes sign between" not in res.stdout  # every sign change is on that line


def test_rrp_arm_draws_d3_zero_and_q2_lines(plot):
    res, fig = plot(RRP, "--rows", "vx,vy,vz", "--grid", "q2,d3", "--steps", "41")
    entries, ax = drawn(fig)
    d3 = fig.axes[0].collections[0].get_array().reshape(41, 41)  # the map: |det J_v|
    q2 = np.radians(np.linspace(-180, 180, 41))
    L = 0.4  # the prismatic range without limits: ±(sum of the chain's offsets)
    d = np.linspace(-L, L, 41)
    assert np.allclose(d3, d[:, None] ** 2 * np.abs(np.sin(q2))[None, :], atol=1e-12)  # d3² |sin q2|
    _, q2_lines = entry(entries, "q2 = 0°, ±180°")
    _, d3_line = entry(entries, "d3 = 0 ")
    assert len(entries) == 2
    xy = points(q2_lines)
    assert np.abs(np.sin(np.radians(xy[:, 0]))).max() < 1e-12 and np.ptp(xy[:, 1]) == pytest.approx(2 * L)
    xy = points(d3_line)
    assert np.abs(xy[:, 1]).max() < 1e-12 and np.ptp(xy[:, 0]) == pytest.approx(360)
    assert ax.get_xlabel() == "q2 (°)" and ax.get_ylabel() == "d3 (file's length unit)"
    assert ax.get_title().endswith("\nq1 = 0")
    no_contours(ax)


def test_rrp_arm_nothing_drawn_where_sigma_min_is_large(plot):
    """Every point drawn is within a grid step of the closed form's zero set; the map is
    far from 0 elsewhere, so nothing marks a false boundary."""
    _, fig = plot(RRP, "--rows", "vx,vy,vz", "--grid", "q2,d3", "--steps", "30")
    entries, _ = drawn(fig)
    hq, hd = 360 / 29, 0.8 / 29
    for label, artist in entries.items():
        xy = points(artist)
        assert len(xy), label
        near_q2 = np.abs(np.sin(np.radians(xy[:, 0]))) <= math.sin(math.radians(hq))
        near_d3 = np.abs(xy[:, 1]) <= hd
        assert (near_q2 | near_d3).all(), label


def test_stanford_prismatic_axis_in_metres(plot):
    _, fig = plot("stanford", "--rows", "vx,vy,vz", "--grid", "q2,d3", "--steps", "35")
    entries, ax = drawn(fig)
    assert ax.get_ylabel() == "d3 (m)" and ax.get_xlabel() == "q2 (°)"
    # d3 within its limits [0.3048, 1.27]: only q2 = 0 (q2 = ±180° is outside ±170°)
    label, line = entry(entries, "q2 = 0°")
    assert list(entries) == [label] and np.allclose(points(line)[:, 0], 0, atol=1e-9)
    assert fig.axes[1].get_ylabel() == "σ_min of J (rows vx, vy, vz)"


def test_planar_3r_isolated_singular_points(plot):
    _, fig = plot("planar-3r", "--rows", "vx,vy", "--grid", "q2,q3", "--steps", "37")
    entries, _ = drawn(fig)
    label, dots = entry(entries, "singular grid points")
    assert list(entries) == [label] and label.endswith(": 9")
    xy = points(dots)
    assert len(xy) == 9
    assert (np.abs(np.sin(np.radians(xy))) < 1e-9).all()  # every link on one line


def _puma_distances(q2, q3):
    """First-order distances |f| / |∇f| (rad) to the Puma's elbow and shoulder zero sets."""
    elbow = D4 * np.cos(q3) + A3 * np.sin(q3)
    shoulder = A2 * np.cos(q2) + A3 * np.cos(q2 + q3) - D4 * np.sin(q2 + q3)
    g2 = -A2 * np.sin(q2) - A3 * np.sin(q2 + q3) - D4 * np.cos(q2 + q3)
    g3 = -A3 * np.sin(q2 + q3) - D4 * np.cos(q2 + q3)
    return np.abs(elbow) / np.hypot(D4, A3), np.abs(shoulder) / np.hypot(g2, g3)


def test_puma_curves_between_grid_points_follow_the_closed_forms(plot):
    res, fig = plot("puma560", "-q", "0,0,0,0,30,0", "--deg", "--grid", "q2,q3", "--steps", "61")
    entries, ax = drawn(fig)
    step = math.radians(270 / 60)
    elbow_q3 = math.degrees(math.atan2(-D4, A3))  # -87.31°, inside q3's limits [-225°, 45°]
    label, elbow = entry(entries, "q3 ≈ ")
    assert label.startswith(f"q3 ≈ {elbow_q3:.4g}° (between grid values")
    xy = points(elbow)
    assert np.allclose(xy[:, 1], elbow_q3, atol=0.01) and np.ptp(xy[:, 0]) == pytest.approx(270)
    label, curves = entry(entries, "other curves det J = 0")
    assert len(entries) == 2
    q2, q3 = np.radians(points(curves)).T
    d_elbow, d_shoulder = _puma_distances(q2, q3)
    assert (d_shoulder < step).all()  # the elbow's own line is drawn once, as the named line
    assert len(q2) > 60
    assert "singular at 0 of 3721 grid points" in res.stdout
    assert f"Singular on the whole line q3 ≈ {elbow_q3:.4g}°, between grid values" in res.stdout
    assert "det J changes sign between" in res.stdout
    assert ax.get_title() == ("Puma 560: |det J| over q2, q3\nq1 = 0, q4 = 0, q5 = 30°, q6 = 0")
    no_contours(ax)


def test_puma_wrist_and_elbow_between_grid_values(plot):
    """q5 = 0 (the wrist) and the elbow, neither on the grid with 60 steps."""
    res, fig = plot("puma560", "-q", "0,0,0,0,30,0", "--deg", "--grid", "q3,q5", "--steps", "60")
    entries, _ = drawn(fig)
    _, elbow = entry(entries, "q3 ≈ -87.31°")
    _, wrist = entry(entries, "q5 ≈ 0°")
    assert len(entries) == 2
    assert np.allclose(points(elbow)[:, 0], math.degrees(math.atan2(-D4, A3)), atol=0.01)
    assert np.abs(points(wrist)[:, 1]).max() < 1e-6
    assert "det J changes sign between" not in res.stdout


def test_no_singular_set_says_so(plot, tmp_path):
    f = tmp_path / "arm.yaml"
    f.write_text("joints:\n  - {a: 1}\n  - {a: 1, limits: [10, 170]}\nangle_unit: deg\n")
    _, fig = plot(str(f), "--rows", "vx,vy", "--grid", "q1,q2", "--steps", "21")
    entries, ax = drawn(fig)
    # |sin q2| >= sin 10° on the whole grid
    (label,) = entries
    assert label.startswith("no singular set found on this grid")
    assert not any(len(points(a)) for a in [*ax.get_lines(), *ax.collections[1:]])


def test_whole_grid_singular_says_so(plot):
    _, fig = plot("puma560", "--grid", "q2,q3", "--steps", "11")  # q5 = 0: the wrist, everywhere
    entries, ax = drawn(fig)
    (label,) = entries
    assert label.startswith("singular at every grid point")
    assert not any(len(points(a)) for a in [*ax.get_lines(), *ax.collections[1:]])


def test_the_json_grid_path_does_not_load_matplotlib(tmp_path):
    loaded = modules_loaded("singularities", "planar-2r", "--rows", "vx,vy", "--grid", "q1,q2", "--steps", "5",
                            "--json")
    assert "jaccli.singular.grid" in loaded
    assert not {"matplotlib", "contourpy"} & {m.split(".")[0] for m in loaded}
    loaded = modules_loaded("singularities", "planar-2r", "--rows", "vx,vy", "--grid", "q1,q2", "--steps", "5",
                            "--json", "--plot", str(tmp_path / "m.png"))
    assert "matplotlib" in {m.split(".")[0] for m in loaded}
