"""`jaccli grade`, singularities questions: careful answers within the tolerance are right.

The true families come from closed forms written out here (Corke's Puma 560, a 3-joint
URDF arm with an elbow offset); the answers are those closed forms rounded to a number of
significant figures, in degrees or radians, and the expected verdict is whether the
rounding stays within the question's stated tolerance (atol + rtol·|value|, in the
question's unit).
"""

import json
import math
import pathlib

import pytest

from jaccli import grade as grading

WRIST = pathlib.Path(__file__).resolve().parents[1] / "examples" / "grade" / "wrist.yaml"
A2, A3, D4 = 0.4318, 0.0203, 0.4318  # Corke's Puma 560
ELBOW = math.atan2(-D4, A3)  # a3 sin q3 + d4 cos q3 = 0: q3 = -87.3084°, and + 180°
SHOULDER = "cos(q2) + {c}*cos(q2+q3) - sin(q2+q3) = 0"  # (a2 c2 + a3 c23 − d4 s23) / a2, d4 = a2


def sig(x: float, figures: int) -> float:
    return float(f"{x:.{figures}g}")


def grade(tmp_path, robot, answers: dict, **question):
    """The checks of one submission: one singularities question per answer."""
    doc = {"questions": [{"id": k, "robot": robot, "quantity": "singularities", **question} for k in answers]}
    path = tmp_path / "hw.json"
    path.write_text(json.dumps(doc))
    task = grading.load_assignment(str(path), allow_paths=True)
    return {c.id: c for c in grading.grade_submission(task, answers, "hw", 0).checks}


def angle(v: float, unit: str, figures: int) -> str:
    return f"{sig(math.degrees(v), figures)}" if unit == "deg" else f"{sig(v, figures)}"


def within(error: float, value: float, margin: float = 1.0) -> bool:
    return error <= margin * (1e-3 + 1e-3 * abs(value))  # the default atol, rtol


@pytest.mark.parametrize("unit", ["deg", "rad"])
def test_puma_families_rounded(tmp_path, unit):
    """Each root rounded to 2–6 figures: right when the rounding is within the tolerance
    (with a margin either side of it), wrong when it is beyond."""
    answers, want = {}, {}
    for figures in (2, 3, 4, 6):
        roots = [ELBOW, ELBOW + math.pi]
        shown = [angle(r, unit, figures) for r in roots]
        to_unit = math.degrees if unit == "deg" else float
        errors = [abs(float(t) - to_unit(r)) for t, r in zip(shown, roots)]
        if all(within(e, to_unit(r), 0.8) for e, r in zip(errors, roots)):
            want[f"f{figures}"] = "correct"
        elif any(not within(e, to_unit(r), 1.25) for e, r in zip(errors, roots)):
            want[f"f{figures}"] = "wrong"
        else:
            continue  # at the tolerance itself: either verdict is fair
        half = "180" if unit == "deg" else "pi"
        answers[f"f{figures}"] = [f"q3 = {shown[0]}", f"q3 = {shown[1]}", "q5 = 0", f"q5 = {half}",
                                  SHOULDER.format(c=sig(A3 / A2, max(figures, 2)))]
    assert set(want.values()) == {"correct", "wrong"}  # both verdicts are exercised
    got = grade(tmp_path, "puma560", answers, unit=unit)
    assert {k: c.verdict for k, c in got.items()} == want, {k: c.message for k, c in got.items()}


def test_puma_coefficient_and_degrees(tmp_path):
    """unit: deg applies to every angle: `q5 = 180`, `q5 = pi` (pi is 180°), `-87.3deg`;
    a coefficient far off its value is wrong, and so is a root one degree off."""
    base = ["q3 = -87.31", "q3 = 92.69deg", "q5 = 0"]
    answers = {"exact": [f"q3 = atan2({A3}, {D4}) - pi/2", "q3 = atan2(-0.4318, 0.0203) + pi", "q5 = 0",
                         "q5 = 180", SHOULDER.format(c=A3 / A2)],
               "pi": base + ["q5 = pi", SHOULDER.format(c=0.047)],
               "coefficient": base + ["q5 = 180", SHOULDER.format(c=0.06)],
               "no_coefficient": base + ["q5 = 180", SHOULDER.format(c=0)],
               "one_degree": base + ["q5 = 179", SHOULDER.format(c=0.047)],
               "radians_as_degrees": base + ["q5 = 3.1416", SHOULDER.format(c=0.047)]}
    got = grade(tmp_path, "puma560", answers, unit="deg")
    assert {k: c.verdict for k, c in got.items()} == {
        "exact": "correct", "pi": "correct", "coefficient": "wrong", "no_coefficient": "wrong",
        "one_degree": "wrong", "radians_as_degrees": "wrong"}, {k: c.message for k, c in got.items()}
    assert "misses" in got["one_degree"].message and "q5 = 180°" in got["one_degree"].message


def test_what_the_search_prints_is_right(run, tmp_path):
    """The families `jaccli singularities puma560 --search` prints, as printed (·, −, °,
    ±), and rounded to 4 figures, are right on a question in degrees and one in radians."""
    res = run("singularities", "puma560", "--search")
    assert res.exit_code == 0
    printed = [line.split("│")[2].strip() for line in res.stdout.splitlines() if line.startswith("│")
               and line.split("│")[1].strip().isdigit() and "=" in line.split("│")[2]]
    assert any("°" in c for c in printed) and any("·" in c for c in printed), printed

    def four(text):
        import re
        return re.sub(r"\d+\.\d+", lambda m: f"{float(m.group()):.4g}", text)

    answers = {"deg": printed, "rad": printed, "deg4": [four(c) for c in printed]}
    for unit in ("deg", "rad"):
        got = grade(tmp_path, "puma560", {k: v for k, v in answers.items() if k.startswith(unit[:3])}, unit=unit)
        assert {c.verdict for c in got.values()} == {"correct"}, {k: c.message for k, c in got.items()}


def test_planar_2r_in_degrees(tmp_path):
    got = grade(tmp_path, "planar-2r", {"a": ["q2 = 0", "q2 = 180"], "b": "q2 = 0 or q2 = -180deg",
                                        "c": ["q2 = 0", "q2 = 181"], "d": ["q2 = 0", "q2 = 3.14159"]},
                unit="deg", rows="vx,vy")
    assert {k: c.verdict for k, c in got.items()} == {"a": "correct", "b": "correct", "c": "wrong", "d": "wrong"}


# A yaw-pitch-pitch arm: link 2 of length 1 along x, the tool at (0.4, 0, 0.1) from joint 3.
# Elbow: the tool vector R_y(q3)(0.4, 0, 0.1) parallel to link 2: −0.4 sin q3 + 0.1 cos q3 = 0,
# q3 = atan(0.25) (and + 180°); shoulder: the tool on the axis of joint 1:
# cos q2 + 0.4 cos(q2+q3) + 0.1 sin(q2+q3) = 0.
URDF_3R = """<robot name="ypp">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tcp"/>
  <joint name="q1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>
  <joint name="q2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>
  <joint name="q3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="1 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>
  <joint name="tool" type="fixed"><parent link="l3"/><child link="tcp"/><origin xyz="0.4 0 0.1"/></joint>
</robot>
"""


@pytest.mark.parametrize("unit", ["deg", "rad"])
def test_urdf_arm_rounded(tmp_path, unit):
    (tmp_path / "ypp.urdf").write_text(URDF_3R)
    elbow = math.atan(0.25)
    shoulder = "cos(q2) + 0.4*cos(q2+q3) + 0.1*sin(q2+q3) = 0"
    exact = [f"q3 = {angle(elbow, unit, 12)}", f"q3 = {angle(elbow - math.pi, unit, 12)}", shoulder]
    rounded = [f"q3 = {angle(elbow, unit, 4)}", f"q3 = {angle(elbow - math.pi, unit, 4)}", shoulder]
    off = 0.5 if unit == "deg" else 0.01  # beyond 1e-3 + 1e-3·|q3|
    shifted = [f"q3 = {float(angle(elbow, unit, 12)) + off}", exact[1], shoulder]
    got = grade(tmp_path, "ypp.urdf", {"exact": exact, "rounded": rounded, "shifted": shifted,
                                       "sign": [f"q3 = -{angle(elbow, unit, 6)}", exact[1], shoulder]},
                unit=unit, rows="vx,vy,vz", tip="tcp")
    assert {k: c.verdict for k, c in got.items()} == {"exact": "correct", "rounded": "correct",
                                                      "shifted": "wrong", "sign": "wrong"}, \
        {k: c.message for k, c in got.items()}


def test_within_limits(run, tmp_path):
    """Puma q5 = ±180° lies outside the joint limits: `q5 = 0` alone is right only when the
    question grades within the limits (`limits: true`, `--within-limits`)."""
    answer = ["q3 = -87.31", "q5 = 0", SHOULDER.format(c=0.047)]
    assert grade(tmp_path, "puma560", {"s": answer}, unit="deg")["s"].verdict == "wrong"
    check = grade(tmp_path, "puma560", {"s": answer}, unit="deg", limits=True)["s"]
    assert check.verdict == "correct" and "within the joint limits" in check.message
    assert grade(tmp_path, "puma560", {"s": answer[1:]}, unit="deg", limits=True)["s"].verdict == "wrong"
    path = tmp_path / "hw.json"
    path.write_text(json.dumps({"questions": [{"id": "s", "robot": "puma560", "quantity": "singularities",
                                               "unit": "deg"}], "answers": {"s": answer}}))
    assert run("grade", path).exit_code == 1
    assert run("grade", path, "--within-limits").exit_code == 0


# ---------------------------------------------------------------- one report, three forms


def test_json_csv_and_gradescope_agree(run, tmp_path):
    """The same name (student, else the file's stem), file, points, maximum and status
    words in the JSON report, the CSV and Gradescope's results.json; a malformed
    submission has its row, with the reason, and no points."""
    import csv

    task = tmp_path / "hw.json"
    task.write_text(json.dumps({"questions": [
        {"id": "det", "robot": "planar-2r", "quantity": "det", "rows": "vx,vy", "points": 2},
        {"id": "s", "robot": "planar-2r", "quantity": "singularities", "rows": "vx,vy", "unit": "deg"}]}))
    alice = tmp_path / "alice.json"
    alice.write_text(json.dumps({"student": "Alice", "answers": {"det": "L1*L2*sin(q2)", "s": ["q2 = 0", "q2 = 180"]}}))
    bob = tmp_path / "bob.json"
    bob.write_text(json.dumps({"answers": {"det": "L1*L2*cos(q2)", "s": "sin(q2) = 0"}}))
    carol = tmp_path / "carol.yaml"
    carol.write_text("answers: {det: [1, 2\n")
    out = tmp_path / "grades.csv"
    res = run("grade", task, alice, bob, carol, "--json", "--csv", out)
    assert res.exit_code == 2
    subs = json.loads(res.stdout)["submissions"]
    rows = list(csv.reader(out.read_text().splitlines()))
    assert rows[0] == ["name", "file", "det", "s", "total", "max_points", "status"]
    assert [s["name"] for s in subs] == [r[0] for r in rows[1:]] == ["Alice", "bob", "carol"]
    assert [s["file"] for s in subs] == [r[1] for r in rows[1:]] == [str(alice), str(bob), str(carol)]
    assert [s["status"] for s in subs] == [r[-1].split(":")[0] for r in rows[1:]] == ["graded", "graded", "not graded"]
    assert [r[-2] for r in rows[1:]] == ["3"] * 3 and [s["max_points"] for s in subs] == [3] * 3
    assert rows[1][2:5] == ["2", "1", "3"] and rows[2][2:5] == ["0", "1", "1"] and rows[3][2:5] == ["", "", ""]
    assert [s["points"] for s in subs] == [3, 1, None] and "carol.yaml:2" in rows[3][-1]
    for sub, path in ((subs[0], alice), (subs[1], bob), (subs[2], carol)):
        results = tmp_path / "results.json"
        run("grade", task, path, "--gradescope", results)
        gs = json.loads(results.read_text())
        assert gs["score"] == (sub["points"] or 0) and sub["name"] in gs["output"]
        assert [(t["name"], t["score"], t["max_score"]) for t in gs["tests"]] == [
            (c["id"], c["points"], c["max_points"]) for c in sub["questions"]]
        assert all(t["output"].startswith(c["verdict"]) for t, c in zip(gs["tests"], sub["questions"]))
    assert "not graded" in gs["output"] and "carol.yaml:2" in gs["output"]
    res = run("grade", task, alice, bob, "--gradescope", tmp_path / "r.json")
    assert res.exit_code == 2 and res.stderr.startswith("Error: --gradescope writes one submission")


# ---------------------------------------------------------------- hints for slips


def _fk_2r(q1, q2, L1=1.0, L2=1.0):
    c1, s1, c12, s12 = math.cos(q1), math.sin(q1), math.cos(q1 + q2), math.sin(q1 + q2)
    return [[c12, -s12, 0, L1 * c1 + L2 * c12], [s12, c12, 0, L1 * s1 + L2 * s12], [0, 0, 1, 0], [0, 0, 0, 1]]


def _j_2r(q1, q2, L1=1.0, L2=1.0):
    """The lecture's planar 2R, rows vx, vy, wz, in base axes."""
    s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
    return [[-L1 * s1 - L2 * s12, -L2 * s12], [L1 * c1 + L2 * c12, L2 * c12], [1.0, 1.0]]


def _graded(tmp_path, questions, answers):
    path = tmp_path / "hw.json"
    path.write_text(json.dumps({"questions": questions}))
    task = grading.load_assignment(str(path), allow_paths=True)
    return {c.id: c for c in grading.grade_submission(task, answers, "hw", 0).checks}


def test_hints_for_slips(tmp_path):
    import numpy as np

    q = [0.4, -1.1]
    T, J = np.array(_fk_2r(*q)), np.array(_j_2r(*q))
    c12, s12 = math.cos(q[0] + q[1]), math.sin(q[0] + q[1])
    R = np.array([[c12, -s12], [s12, c12]])  # the tool's axes in the plane: J in tool axes is Rᵀ J
    J_tool = np.vstack([R.T @ J[:2], J[2:]])
    flipped = J.copy()
    flipped[:, 1] *= -1
    wrist = [30, 50, -20]  # the wrist's ZYZ angles are its joint angles
    base = {"robot": "planar-2r", "q": q, "rtol": 1e-6, "atol": 1e-6}
    questions = [{"id": "T_t", "quantity": "fk", **base}, {"id": "minus", "quantity": "fk", **base},
                 {"id": "col", "quantity": "jacobian", "rows": "vx,vy,wz", **base},
                 {"id": "order", "quantity": "jacobian", "rows": "vx,vy,wz", **base},
                 {"id": "frame", "quantity": "jacobian", "rows": "vx,vy,wz", **base},
                 {"id": "euler", "quantity": "euler_zyz", "robot": str(WRIST), "q": wrist, "unit": "deg"},
                 {"id": "T_tool", "quantity": "fk", **base}, {"id": "right", "quantity": "fk", **base}]
    answers = {"T_t": T.T.tolist(), "minus": (-T).tolist(), "col": flipped.tolist(),
               "order": J[[2, 0, 1]].tolist(), "frame": J_tool.tolist(),
               "euler": [math.radians(a) for a in wrist], "T_tol": T.tolist(), "right": T.tolist()}
    got = _graded(tmp_path, questions, answers)
    says = {"T_t": "transposed", "minus": "opposite sign", "col": "sign of column 1", "order": "another order",
            "frame": "tool axes", "euler": "radians", "T_tool": "did you mean 'T_tol'"}
    for k, phrase in says.items():
        assert got[k].verdict in ("wrong", "missing") and phrase in (got[k].hint or ""), (k, got[k].message)
        assert phrase in got[k].message
    assert got["right"].verdict == "correct" and got["right"].hint is None


def test_hints_for_expression_answers(tmp_path):
    J = [["-L1*sin(q1) - L2*sin(q1+q2)", "-L2*sin(q1+q2)"], ["L1*cos(q1) + L2*cos(q1+q2)", "L2*cos(q1+q2)"]]
    Jt = [list(r) for r in zip(*J)]
    minus = [[f"-({e})" for e in row] for row in J]
    questions = [{"id": k, "robot": "planar-2r", "quantity": "jacobian", "rows": "vx,vy"} for k in ("t", "m", "ok")]
    got = _graded(tmp_path, questions, {"t": Jt, "m": minus, "ok": J})
    assert got["t"].verdict == "wrong" and "transposed" in got["t"].hint
    assert got["m"].verdict == "wrong" and "opposite sign" in got["m"].hint
    assert got["ok"].verdict == "correct" and got["ok"].hint is None


def test_did_you_mean_for_assignment_keys_and_quantities(run, tmp_path):
    for raw, says, not_said in (({"quantiy": "fk"}, "did you mean 'quantity' for 'quantiy'?", "wrench"),
                                ({"quantity": "jacobain"}, "did you mean 'jacobian'?", None),
                                ({"quantity": "fk", "pionts": 2}, "did you mean 'points' for 'pionts'?", None)):
        path = tmp_path / "hw.json"
        path.write_text(json.dumps({"questions": [{"id": "a", "robot": "planar-2r", **raw}]}))
        res = run("grade", path)
        assert res.exit_code == 2 and says in res.stderr, res.stderr
        assert not_said is None or not_said not in res.stderr
    path.write_text(json.dumps({"questions": [{"id": "a", "robot": "planar-2r", "quantity": "fk", "q": [0, 0]}],
                                "answer": {"a": 1}}))
    assert "did you mean 'answers' for 'answer'?" in run("grade", path).stderr


def test_more_slips_and_slip_points(tmp_path):
    import numpy as np

    q = [0.4, -1.1]
    J = np.array(_j_2r(*q))
    wrist = [30, 50, -20]  # ZYZ angles; the other solution is (210, -50, 160)
    base = {"robot": "planar-2r", "q": q, "rtol": 1e-6, "atol": 1e-6}
    questions = [{"id": "row", "quantity": "jacobian", "rows": "vx,vy,wz", **base},
                 {"id": "col", "quantity": "jacobian", "rows": "vx,vy,wz", **base},
                 {"id": "other", "quantity": "euler_zyz", "robot": str(WRIST), "q": wrist, "unit": "deg"},
                 {"id": "sign", "quantity": "jacobian", "rows": "vx,vy,wz", "points": 2, **base},
                 {"id": "wrong", "quantity": "jacobian", "rows": "vx,vy,wz", **base},
                 {"id": "T_tool", "quantity": "fk", **base}]
    answers = {"row": J[[0, 2]].tolist(), "col": J[:, :1].tolist(), "other": [210, 50, 160],
               "sign": (-J).tolist(), "wrong": (2 * J).tolist(), "T_tol": _fk_2r(*q)}
    got = _graded(tmp_path, questions, answers)
    assert "row 1 is missing" in got["row"].hint and "column 1 is missing" in got["col"].hint
    assert "other solution" in got["other"].hint and "−θ" in got["other"].hint
    assert got["wrong"].hint is None and "would be right here" in got["T_tool"].hint
    assert {c.points for c in got.values()} == {0}  # hints earn nothing by default
    for c in got.values():
        assert c.verdict in ("wrong", "missing")
    path = tmp_path / "hw.json"
    path.write_text(json.dumps({"slip_points": 0.5, "questions": questions}))
    task = grading.load_assignment(str(path), allow_paths=True)
    graded = {c.id: c for c in grading.grade_submission(task, answers, "hw", 0).checks}
    assert {k: c.points for k, c in graded.items()} == {"row": 0.5, "col": 0.5, "other": 0.5, "sign": 1.0,
                                                        "wrong": 0.0, "T_tool": 0.5}
    assert {c.verdict for c in graded.values()} == {"wrong", "missing"}


# ---------------------------------------------------------------- a different problem for every student

VARIANT = {"seed": 7, "questions": [{
    "id": "T", "text": "fk with L1 = {L1} at q = {q}", "robot": "planar-2r", "quantity": "fk", "unit": "deg",
    "parameters": {"L1": {"range": [0.5, 1.5], "step": 0.1}, "L2": 0.5},
    "q": [{"range": [10, 80], "step": 5}, 45]}]}


def _drawn(seed, student, qid, key, lo, hi, step):
    """The documented draw: lo + k·step, k = SHA-256(seed, student, question, key) mod count."""
    import hashlib

    count = int(round((hi - lo) / step)) + 1
    digest = hashlib.sha256("\0".join(map(str, (seed, student, qid, key))).encode()).digest()
    return lo + step * (int.from_bytes(digest[:8], "big") % count)


def test_variants_sheets_and_grading(run, tmp_path, monkeypatch):
    task = tmp_path / "hw.json"
    task.write_text(json.dumps(VARIANT))
    students = ["alice", "bob", "carol", "dave"]
    sheets = {}
    for who in students:
        res = run("grade", task, "--sheet", who, "--json")
        assert res.exit_code == 0, res.stderr
        sheets[who] = json.loads(res.stdout)["questions"][0]
        assert run("grade", task, "--sheet", who, "--json").stdout == res.stdout  # the same on every run
        L1, q1 = sheets[who]["parameters"]["L1"], sheets[who]["q"][0]
        assert L1 == pytest.approx(_drawn(7, who, "T", "L1", 0.5, 1.5, 0.1))
        assert q1 == pytest.approx(_drawn(7, who, "T", "q[0]", 10, 80, 5))
        assert f"L1 = {L1:g}" in sheets[who]["text"]
    assert len({(s["parameters"]["L1"], s["q"][0]) for s in sheets.values()}) > 1
    a, b = sheets["alice"], sheets["bob"]
    assert (a["parameters"]["L1"], a["q"][0]) != (b["parameters"]["L1"], b["q"][0])
    mine = _fk_2r(math.radians(a["q"][0]), math.radians(45), a["parameters"]["L1"], 0.5)
    subs = []
    for who in ("alice", "bob", None):
        path = tmp_path / f"{who}.json"
        path.write_text(json.dumps({"answers": {"T": mine}, **({"student": who} if who else {})}))
        subs.append(path)
    res = run("grade", task, *subs, "--json")
    data = json.loads(res.stdout)["submissions"]
    assert [s["status"] for s in data] == ["graded", "graded", "not graded"]
    assert data[0]["questions"][0]["verdict"] == "correct" and data[1]["questions"][0]["verdict"] == "wrong"
    assert "no 'student'" in data[2]["error"]
    latex = run("grade", task, "--sheet", "alice", "--format", "latex").stdout
    assert latex.startswith("\\documentclass") and "\\end{document}" in latex
    roster = tmp_path / "ids.txt"
    roster.write_text("alice\nbob\n")
    monkeypatch.chdir(tmp_path)
    res = run("grade", task, "--roster", roster)
    assert res.exit_code == 0 and (tmp_path / "sheet-alice.txt").exists() and (tmp_path / "sheet-bob.txt").exists()
    assert f"L1 = {a['parameters']['L1']:g}" in (tmp_path / "sheet-alice.txt").read_text()


def test_hints_for_the_other_dh_convention_and_radians_in_a_condition(tmp_path):
    """fk of the planar 2R (standard DH: T = Rz(q1) Tx(L1) Rz(q2) Tx(L2)) worked with the
    modified convention gets its hint; so does a singular set in radians on a degree question."""
    import numpy as np

    q = [0.4, -1.1]
    # the same table read as modified DH: A_i = Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i) with
    # a_0 = L1, a_1 = L2 (and no a_2): T = Tx(L1)·Rz(q1)·Tx(L2)·Rz(q2)
    def rz(a):
        return np.array([[math.cos(a), -math.sin(a), 0, 0], [math.sin(a), math.cos(a), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])

    def tx(d):
        T = np.eye(4)
        T[0, 3] = d
        return T

    modified = tx(1) @ rz(q[0]) @ tx(1) @ rz(q[1])
    questions = [{"id": "T", "robot": "planar-2r", "quantity": "fk", "q": q, "rtol": 1e-6, "atol": 1e-6},
                 {"id": "s", "robot": "planar-2r", "quantity": "singularities", "rows": "vx,vy", "unit": "deg"}]
    got = _graded(tmp_path, questions, {"T": modified.tolist(), "s": ["q2 = 0", "q2 = 3.14159"]})
    assert got["T"].verdict == "wrong" and "modified DH" in (got["T"].hint or ""), got["T"].message
    assert got["s"].verdict == "wrong" and "radians" in (got["s"].hint or ""), got["s"].message
