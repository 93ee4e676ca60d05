"""Small things users tripped over: info's parameters and masses, display noise, the
phi - psi range, ASCII csv headers."""

import json

import numpy as np
import pytest
from conftest import check_schema, run_json


def test_info_shows_named_parameters_with_values_and_overrides(run):
    res = run("info", "examples/planar-2r.yaml", "-p", "L1=2")
    assert res.exit_code == 0
    assert "Parameters: L1 = 2, L2 = 1" in res.stdout
    data = run_json(run, "info", "examples/planar-2r.yaml", "-p", "L1=2")
    check_schema("info", data)
    assert data["parameters"] == {"L1": 2.0, "L2": 1.0}
    assert run_json(run, "info", "tests/data/urdf/ur5.urdf", "--tip", "tool0")["parameters"] == {}


def test_info_shows_masses_and_centres_of_mass_where_given(run):
    out = run("info", "puma560").stdout
    assert "Link masses" in out and "17.4" in out and "-0.3638 0.006 0.2275" in out
    assert "Link masses" not in run("info", "planar-3r").stdout  # none given: no table
    out = run("info", "tests/data/urdf/panda.urdf", "--tip", "panda_hand_tcp").stdout
    assert "Link masses" in out and "panda_joint7" in out.split("Link masses")[1]


def test_info_shows_rounding_residue_as_zero(run, tmp_path):
    """An origin given as a rotation matrix with rounding residue (cos 90° = 6.1e-17) and
    a tiny offset: the table shows 0, not -1.185e-11° or 1e-17; JSON keeps the numbers."""
    c = float(np.cos(np.pi / 2))
    robot = tmp_path / "noisy.yaml"
    robot.write_text(f"""convention: chain
joints:
  - name: j1
    type: revolute
    axis: [0, 0, 1]
    origin: [[{c}, -1, 0, 1.0e-17], [1, {c}, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  - {{name: j2, type: revolute, axis: [0, 0, 1], origin: {{xyz: [1, 0, 0], rpy: [2.0e-13, 0, 0]}}}}
""")
    res = run("info", str(robot))
    assert res.exit_code == 0, res.stderr
    rows = [line for line in res.stdout.splitlines() if line.startswith("│ j")]
    assert "e-1" not in "".join(rows) and "-0 " not in "".join(rows)
    assert "│ 0 0.5 0 " in rows[0] and "0° 0° 90°" in rows[0] and "0° 0° 0°" in rows[1]


def test_phi_minus_psi_lies_in_the_stated_range(run):
    """theta = 180°, psi = 180° (R = Ry(180°) Rz(180°) = diag(1, -1, -1)): phi - psi = -180°
    is outside (-180°, 180°]; the same angle is 180°."""
    for args, half in ((["--deg"], 180.0), ([], np.pi)):
        data = run_json(run, "euler-zyz", "--matrix", "1,0,0, 0,-1,0, 0,0,-1", *args)
        assert data["singular"] and data["determined"]["expression"] == "phi-psi"
        assert data["determined"]["value"] == pytest.approx(half)
    for psi in np.linspace(-179, 179, 9):  # the value stays what it was elsewhere
        data = run_json(run, "euler-zyz", "--angles", f"0,180,{psi}", "--deg")
        back = run_json(run, "euler-zyz", "--matrix", ",".join(repr(float(v)) for v in np.ravel(data["R"])), "--deg")
        d = back["determined"]["value"]
        assert -180 < d <= 180 and np.isclose(np.cos(np.radians(d)), np.cos(np.radians(-psi)))


@pytest.mark.parametrize("args", [
    ["singularities", "puma560"], ["singularities", "planar-2r", "--rows", "vx,vy"],
    ["statics", "puma560", "--wrench", "1,2,3,0,0,0", "--gravity", "--method", "both"],
    ["velocity", "planar-2r", "--twist", "1,0", "--rows", "vx,vy"], ["fk", "puma560", "--all"],
    ["jacobian", "puma560", "--analytic", "zyz"], ["euler-zyz", "puma560"], ["velocity", "planar-2r", "--qdot", "1,2"]])
def test_batch_csv_headers_are_ascii_like_the_json_names(run, args):
    dof = 2 if "planar-2r" in args else 6
    res = run(*args, "--batch", "-", "--format", "csv", input=",".join(["0.3"] * dof) + "\n")
    assert res.exit_code in (0, 1), res.stderr
    header = res.stdout.splitlines()[0]
    assert header.isascii(), header
    if args[0] == "singularities":
        names = header.split(",")
        assert "measures_sigma_min" in names and "measures_condition_number" in names
        assert "measures_manipulability" in names and "measures_det" in names  # both square
        assert "singular_values_sigma1" in names


@pytest.mark.parametrize("args, message", [
    (["--plot", "map.png"], "Error: --plot belongs to --grid"),
    (["--steps", "5"], "Error: --steps belongs to --grid"),
    (["--steps", "5", "--plot", "map.png"], "Error: --steps and --plot belong to --grid"),
    (["--seed", "3"], "Error: --seed belongs to --search")])
def test_misplaced_options_are_named_as_given(run, args, message):
    res = run("singularities", "planar-2r", "-q", "0,0", *args)
    assert res.exit_code == 2 and res.stderr.startswith(message)


def test_euler_zyz_batch_csv_is_numeric(run):
    """phi1..psi2 and singular 0/1; the second solution nan where there is only one."""
    res = run("euler-zyz", "puma560", "--batch", "-", "--format", "csv", input="0,0.1,0.2,0,0.3,0\n0,0,0,0,0,0\n")
    assert res.exit_code == 0, res.stderr
    header, *rows = res.stdout.splitlines()
    assert header.split(",")[6:] == ["phi1", "theta1", "psi1", "phi2", "theta2", "psi2", "singular"]
    values = np.array([[float(v) for v in row.split(",")] for row in rows])
    data = [json.loads(line) for line in run("euler-zyz", "puma560", "--batch", "-",
                                              input="0,0.1,0.2,0,0.3,0\n0,0,0,0,0,0\n").stdout.splitlines()]
    assert np.array_equal(values[0, 6:12], np.ravel(data[0]["solutions"])) and values[0, 12] == 0
    assert np.array_equal(values[1, 6:9], data[1]["solutions"][0]) and np.isnan(values[1, 9:12]).all()
    assert values[1, 12] == 1 and data[1]["singular"]
