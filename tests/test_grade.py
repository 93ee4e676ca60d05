"""`jaccli grade`: expected values against the lecture's closed forms, every kind of
answer (right, wrong, equivalent, malformed, expressions), many submissions, exit codes.

Expected values here come from closed forms written out in this file (the 2-link arm
of the lecture, its statics example, the spherical wrist whose tool rotation is
Rz(q1) Ry(q2) Rz(q3)), never from jaccli's own output.
"""

import csv
import json
import math
import pathlib

import numpy as np
import pytest
import yaml
from conftest import check_schema

from jaccli import grade as grading

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "grade"
WRIST = str(EXAMPLE / "wrist.yaml")
ALL_QUANTITIES = {"fk", "jacobian", "det", "singular", "singularities", "euler_zyz", "tau", "qdot", "twist", "ik"}
TIGHT = {"rtol": 1e-10, "atol": 1e-10}


# ---------------------------------------------------------------- closed forms (the lecture)


def fk_2r(L1, L2, q1, q2):
    c1, s1, c12, s12 = math.cos(q1), math.sin(q1), math.cos(q1 + q2), math.sin(q1 + q2)
    return [[c12, -s12, 0, L1 * c1 + L2 * c12], [s12, c12, 0, L1 * s1 + L2 * s12], [0, 0, 1, 0], [0, 0, 0, 1]]


def jv_2r(L1, L2, q1, q2):
    s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
    return np.array([[-L1 * s1 - L2 * s12, -L2 * s12], [L1 * c1 + L2 * c12, L2 * c12]])


def j_2r(L1, L2, q1, q2):
    return np.vstack([jv_2r(L1, L2, q1, q2), np.zeros((3, 2)), [[1, 1]]])


def tau_2r_tool(L1, L2, q2, fx, fy):
    """The lecture's statics example: F = (fx, fy) in tool axes."""
    return [L1 * math.sin(q2) * fx + (L1 * math.cos(q2) + L2) * fy, L2 * fy]


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


# ---------------------------------------------------------------- helpers


def write(tmp_path, name, data) -> str:
    path = tmp_path / name
    path.write_text(json.dumps(data))  # JSON is YAML
    return str(path)


def question(qid, quantity, robot="planar-2r", **kw):
    return {"id": qid, "robot": robot, "quantity": quantity, **kw}


def grade_json(run, *args):
    res = run("grade", *args, "--json")
    assert res.exit_code in (0, 1, 2) and res.stdout, res.stderr
    data = json.loads(res.stdout)
    check_schema("grade", data)
    return res.exit_code, data


def verdicts(data, k=0):
    return {c["id"]: c["verdict"] for c in data["submissions"][k]["questions"]}


def self_check(run, tmp_path, questions, answers, *args):
    """Grade a single file holding both questions and answers; (exit code, verdicts, report)."""
    path = write(tmp_path, "hw.json", {**TIGHT, "questions": questions, "answers": answers})
    code, data = grade_json(run, path, "--allow-paths", *args)  # robots from examples/
    return code, verdicts(data), data


# ---------------------------------------------------------------- the example


def test_example_covers_every_quantity_and_its_key_is_right(run):
    doc = yaml.safe_load((EXAMPLE / "assignment.yaml").read_text())
    check_schema("assignment", doc)
    check_schema("assignment", yaml.safe_load((EXAMPLE / "student.yaml").read_text()))
    assert {q["quantity"] for q in doc["questions"]} == ALL_QUANTITIES
    code, data = grade_json(run, EXAMPLE / "assignment.yaml")
    assert code == 0
    sub = data["submissions"][0]
    assert sub["all_correct"] and sub["points"] == sub["max_points"] == 16


def test_example_student(run):
    code, data = grade_json(run, EXAMPLE / "assignment.yaml", EXAMPLE / "student.yaml")
    assert code == 1
    assert verdicts(data) == {
        "T": "correct", "J": "wrong", "J_tool": "wrong", "det": "wrong", "stretched": "correct",
        "singular_2r": "wrong", "singular_scara": "correct", "T_scara": "correct",
        "euler_wrist": "correct", "euler_2r": "correct", "tau": "correct", "qdot": "correct",
        "twist": "missing", "ik_2r": "correct"}
    checks = {c["id"]: c for c in data["submissions"][0]["questions"]}
    assert "wrong shape: expected 3×2, got 2×2" in checks["J_tool"]["message"]
    assert data["submissions"][0]["points"] == 10 and data["submissions"][0]["student"] == "A. Student"
    res = run("grade", EXAMPLE / "assignment.yaml", EXAMPLE / "student.yaml")
    assert res.exit_code == 1
    assert "10 / 16 points" in res.stdout and "missing" in res.stdout and "expected" in res.stdout


# ---------------------------------------------------------------- expected values vs closed forms


def test_numbers_against_the_2r_closed_forms(run, tmp_path):
    rng = np.random.default_rng(7)
    L1, L2 = rng.uniform(0.5, 2, 2)
    q1, q2 = rng.uniform(-np.pi, np.pi, 2)
    fx, fy = rng.normal(size=2)
    qd = rng.normal(size=2)
    common = {"parameters": {"L1": float(L1), "L2": float(L2)}, "q": [float(q1), float(q2)]}
    J = j_2r(L1, L2, q1, q2)
    Jv = jv_2r(L1, L2, q1, q2)
    R = rz(q1 + q2)
    J_tool = np.vstack([R.T @ J[:3], R.T @ J[3:]])
    F_base = np.concatenate([R @ [fx, fy, 0], [0, 0, 0]])
    questions = [
        question("T", "fk", **common),
        question("J", "jacobian", **common),
        question("Jt", "jacobian", frame="tool", **common),
        question("Jv", "jacobian", rows="vx,vy", **common),
        question("det", "det", rows=["vx", "vy"], **common),
        question("tau_tool", "tau", wrench=[float(fx), float(fy), 0, 0, 0, 0], wrench_frame="tool", **common),
        question("tau_base", "tau", wrench=F_base.tolist(), **common),
        question("qdot", "qdot", rows="vx,vy", twist=[0.3, -0.2], **common),
        question("twist", "twist", qdot=qd.tolist(), **common),
        question("twist_tool", "twist", qdot=qd.tolist(), frame="tool", **common),
    ]
    answers = {
        "T": fk_2r(L1, L2, q1, q2), "J": J.tolist(), "Jt": J_tool.tolist(), "Jv": Jv.tolist(),
        "det": L1 * L2 * math.sin(q2),  # the lecture: det J_v = L1 L2 sin q2
        "tau_tool": tau_2r_tool(L1, L2, q2, fx, fy), "tau_base": tau_2r_tool(L1, L2, q2, fx, fy),
        "qdot": np.linalg.solve(Jv, [0.3, -0.2]).tolist(),
        "twist": (J @ qd).tolist(), "twist_tool": (J_tool @ qd).tolist(),
    }
    code, got, _ = self_check(run, tmp_path, questions, answers)
    assert code == 0 and set(got.values()) == {"correct"}
    # each answer is wrong when perturbed by 1e-6 (the tolerances are 1e-10)
    for qid, ans in answers.items():
        bad = (np.asarray(ans, dtype=float) + 1e-6).tolist()
        code, got, _ = self_check(run, tmp_path, questions, {**answers, qid: bad})
        assert code == 1 and got[qid] == "wrong" and list(got.values()).count("wrong") == 1, qid


def test_tool_frame_jacobian_is_the_statics_jacobian(run, tmp_path):
    """J_tool rows vx, vy, wz of the 2R arm = [[L1 s2, 0], [L1 c2 + L2, L2], [1, 1]]."""
    qs = [question("Jt", "jacobian", frame="tool", task="planar", q=[0.4, 1.1])]
    L1 = L2 = 1.0
    ans = [[L1 * math.sin(1.1), 0], [L1 * math.cos(1.1) + L2, L2], [1, 1]]
    assert self_check(run, tmp_path, qs, {"Jt": ans})[1] == {"Jt": "correct"}


def test_velocity_options_against_closed_forms(run, tmp_path):
    """twist at a tool point, qdot from a tool-axes twist, damped and singular rates."""
    L1, L2, q1, q2, d = 0.8, 0.6, 0.5, 1.2, 0.3
    qd, xi, lam = np.array([0.7, -1.1]), np.array([0.4, -0.9]), 0.2
    common = {"parameters": {"L1": L1, "L2": L2}, "q": [q1, q2]}
    # a point at x = d on the tool: the tip of an arm with L2 + d
    v_point = j_2r(L1, L2 + d, q1, q2) @ qd
    # tool axes: J_v in tool axes is [[L1 s2, 0], [L1 c2 + L2, L2]] (the statics Jacobian)
    Jv_tool = np.array([[L1 * math.sin(q2), 0], [L1 * math.cos(q2) + L2, L2]])
    Jv = jv_2r(L1, L2, q1, q2)
    dls = Jv.T @ np.linalg.solve(Jv @ Jv.T + lam**2 * np.eye(2), xi)
    Jv0 = jv_2r(L1, L2, q1, 0.0)  # stretched: rank 1, the minimum-norm least-squares rates
    qs = [question("vp", "twist", qdot=qd.tolist(), point=[d, 0, 0], **common),
          question("qt", "qdot", twist=xi.tolist(), rows="vx,vy", frame="tool", **common),
          question("qd", "qdot", twist=xi.tolist(), rows="vx,vy", damping=lam, **common),
          question("q0", "qdot", twist=xi.tolist(), rows="vx,vy", parameters=common["parameters"], q=[q1, 0])]
    answers = {"vp": v_point.tolist(), "qt": np.linalg.solve(Jv_tool, xi).tolist(), "qd": dls.tolist(),
               "q0": (np.linalg.pinv(Jv0) @ xi).tolist()}
    code, got, _ = self_check(run, tmp_path, qs, answers)
    assert code == 0 and set(got.values()) == {"correct"}, got
    wrong = {"vp": (j_2r(L1, L2, q1, q2) @ qd).tolist(), "qt": np.linalg.solve(Jv, xi).tolist(),
             "qd": np.linalg.solve(Jv, xi).tolist(), "q0": [0, 0]}
    assert self_check(run, tmp_path, qs, wrong)[1] == dict.fromkeys(answers, "wrong")


def test_tau_of_the_wrist_against_its_axes(run, tmp_path):
    """Spherical wrist, all axes through the origin: τ_i = z_{i-1} · n + (z_{i-1} × p) · f,
    z0 = (0, 0, 1), z1 = Rz(q1) y = (−s1, c1, 0), z2 = Rz(q1) Ry(q2) z, p = d3 z2."""
    rng = np.random.default_rng(3)
    q1, q2, q3 = rng.uniform(-np.pi, np.pi, 3)
    F = rng.normal(size=6)
    d3 = 0.1
    z = [np.array([0, 0, 1.0]), rz(q1) @ [0, 1.0, 0], rz(q1) @ ry(q2) @ [0, 0, 1.0]]
    p = d3 * z[2]
    tau = [zi @ F[3:] + np.cross(zi, p) @ F[:3] for zi in z]
    R = rz(q1) @ ry(q2) @ rz(q3)
    F_tool = np.concatenate([R.T @ F[:3], R.T @ F[3:]])
    common = {"robot": WRIST, "q": [float(q1), float(q2), float(q3)]}
    qs = [{"id": "base", "quantity": "tau", "wrench": F.tolist(), **common},
          {"id": "tool", "quantity": "tau", "wrench": F_tool.tolist(), "wrench_frame": "tool", **common}]
    assert self_check(run, tmp_path, qs, {"base": tau, "tool": tau})[1] == {"base": "correct", "tool": "correct"}
    assert self_check(run, tmp_path, qs, {"base": (-np.array(tau)).tolist(), "tool": tau[::-1]})[1] == \
        {"base": "wrong", "tool": "wrong"}


# ---------------------------------------------------------------- Euler angles


@pytest.mark.parametrize("seed", range(3))
def test_euler_equivalent_answers(run, tmp_path, seed):
    rng = np.random.default_rng(seed)
    phi, psi = rng.uniform(-np.pi, np.pi, 2)
    theta = rng.uniform(0.2, np.pi - 0.2)
    q = [float(phi), float(theta), float(psi)]
    R = rz(phi) @ ry(theta) @ rz(psi)
    assert np.allclose(rz(phi + np.pi) @ ry(-theta) @ rz(psi + np.pi), R)  # the other solution
    qs = [question("e", "euler_zyz", robot=WRIST, q=q)]
    right = {
        "same": q,
        "other solution": [phi + np.pi, -theta, psi + np.pi],
        "plus 2 pi": [phi + 2 * np.pi, theta, psi - 2 * np.pi],
        "as strings": [f"{phi} + pi", f"-{theta}", f"{psi} - pi"],
    }
    wrong = {"swapped": [psi, theta, phi], "negated theta": [phi, -theta, psi],
             "degrees": np.degrees(q).tolist()}
    for name, ans in right.items():
        assert self_check(run, tmp_path, qs, {"e": [float(a) if not isinstance(a, str) else a for a in ans]})[1] \
            == {"e": "correct"}, name
    for name, ans in wrong.items():
        _, got, data = self_check(run, tmp_path, qs, {"e": ans})
        assert got == {"e": "wrong"}, name
        shown = data["submissions"][0]["questions"][0]["expected"]  # a ZYZ solution of R
        assert np.allclose(rz(shown[0]) @ ry(shown[1]) @ rz(shown[2]), R)


def test_euler_in_degrees_and_at_the_singularities(run, tmp_path):
    # wrist at theta = 0: R = Rz(q1 + q3), any phi, psi with phi + psi = q1 + q3
    qs = [question("e0", "euler_zyz", robot=WRIST, q=[40, 0, 25], unit="deg"),
          question("epi", "euler_zyz", robot=WRIST, q=[40, 180, 25], unit="deg")]
    key = {"e0": [0, 0, 65], "epi": [0, 180, -15]}  # theta = pi: Rz(a) Ry(pi) Rz(b) = Rz(a - b) Ry(pi)
    assert self_check(run, tmp_path, qs, key)[1] == {"e0": "correct", "epi": "correct"}
    equivalent = {"e0": [65, 0, 0], "epi": [100, 180, 85]}
    assert self_check(run, tmp_path, qs, equivalent)[1] == {"e0": "correct", "epi": "correct"}
    wrong = {"e0": [65, 0, 65], "epi": [100, 180, -85]}
    assert self_check(run, tmp_path, qs, wrong)[1] == {"e0": "wrong", "epi": "wrong"}
    # and the closed form itself: Rz(40°) Ry(180°) Rz(25°) = Rz(a) Ry(180°) Rz(b) iff a - b = 15°
    R = rz(math.radians(40)) @ ry(math.pi) @ rz(math.radians(25))
    assert np.allclose(R, rz(math.radians(100)) @ ry(math.pi) @ rz(math.radians(85)))


def test_euler_expression_answer(run, tmp_path):
    qs = [question("e", "euler_zyz", robot=WRIST), question("e2", "euler_zyz")]
    code, got, _ = self_check(run, tmp_path, qs, {"e": ["q1", "q2", "q3"], "e2": ["q1", 0, "q2"]})
    assert got == {"e": "correct", "e2": "correct"}
    code, got, _ = self_check(run, tmp_path, qs, {"e": ["q3", "q2", "q1"], "e2": ["q1", 0, "-q2"]})
    assert got == {"e": "wrong", "e2": "wrong"}


# ---------------------------------------------------------------- expression answers


JV_RIGHT = [["-L1*sin(q1) - L2*sin(q1+q2)", "-L2*sin(q1+q2)"], ["L1*cos(q1) + L2*cos(q1+q2)", "L2*cos(q1+q2)"]]


def test_expression_answers_right_and_subtly_wrong(run, tmp_path):
    qs = [question("Jv", "jacobian", rows="vx,vy"), question("det", "det", rows="vx,vy"),
          question("tau", "tau", wrench=[3, -2, 0, 0, 0, 0], wrench_frame="tool")]
    right = {"Jv": JV_RIGHT, "det": "L1*L2*sin(q2)",
             "tau": ["3*L1*sin(q2) - 2*(L1*cos(q2) + L2)", "-2*L2"]}
    code, got, data = self_check(run, tmp_path, qs, right)
    assert code == 0 and set(got.values()) == {"correct"}
    assert "random points" in data["submissions"][0]["questions"][0]["message"]

    sign = [row[:] for row in JV_RIGHT]
    sign[0][1] = "L2*sin(q1+q2)"
    swapped = [row[:] for row in JV_RIGHT]
    swapped[1][0] = "L1*cos(q1+q2) + L2*cos(q1)"  # c12 and c1 swapped: equal when L1 = L2 (planar-2r's 1, 1)
    for ans in (sign, swapped):
        code, got, data = self_check(run, tmp_path, qs, {**right, "Jv": ans})
        assert code == 1 and got["Jv"] == "wrong"
        check = data["submissions"][0]["questions"][0]
        point = check["point"]
        L1, L2 = point["parameters"]["L1"], point["parameters"]["L2"]
        q1, q2 = point["q"]["q1"], point["q"]["q2"]
        assert np.allclose(check["expected"], jv_2r(L1, L2, q1, q2))  # the report's point is real
        assert not np.allclose(check["given"], jv_2r(L1, L2, q1, q2), rtol=1e-3, atol=1e-3)
    assert L1 != L2  # the swap is found only at a random parameter draw
    code, got, _ = self_check(run, tmp_path, qs, {**right, "det": "L1*L2*sin(q1)"})
    assert got["det"] == "wrong"
    code, got, _ = self_check(run, tmp_path, qs, {**right, "tau": ["3*L1*sin(q2) - 2*(L1*cos(q2) + L2)", "-2*L1"]})
    assert got["tau"] == "wrong"


def test_expression_with_the_parameters_substituted(run, tmp_path):
    """An answer naming no parameter is checked at the question's parameters (L1 = L2 = 1
    here), one naming any is checked at random parameter values too."""
    qs = [question("T", "fk")]
    ans = [["cos(q1+q2)", "-sin(q1+q2)", 0, "cos(q1) + cos(q1+q2)"],
           ["sin(q1+q2)", "cos(q1+q2)", "0", "sin(q1) + sin(q1+q2)"], [0, 0, 1, 0], [0, 0, 0, "1"]]
    assert self_check(run, tmp_path, qs, {"T": ans})[1] == {"T": "correct"}
    ans[3][3] = "2"
    assert self_check(run, tmp_path, qs, {"T": ans})[1] == {"T": "wrong"}
    ans[3][3] = "L1/L2"  # 1 at the question's parameters only
    assert self_check(run, tmp_path, qs, {"T": ans})[1] == {"T": "wrong"}


# ---------------------------------------------------------------- singularities


@pytest.mark.parametrize("answer", [
    ["q2 = 0", "q2 = pi"], "q2 = 0 or q2 = pi", "sin(q2) = 0", ["L1*L2*sin(q2) = 0"],
    ["q2 = 0", "q2 = 180deg", "L1 = 0"], ["q2 = -pi", "q2 = 2*pi"], ["0 = sin(q2)"]])
def test_singularities_right(run, tmp_path, answer):
    qs = [question("s", "singularities", rows="vx,vy")]
    assert self_check(run, tmp_path, qs, {"s": answer})[1] == {"s": "correct"}


@pytest.mark.parametrize("answer, says", [
    (["q2 = 0"], "misses"), (["q2 = pi"], "misses"), (["cos(q2) = 0"], "misses"),
    (["q2 = 0", "q2 = pi", "q1 = 0"], "not singular"), (["q2 = 0", "q2 = pi", "q2 = 1"], "not singular"),
])
def test_singularities_wrong(run, tmp_path, answer, says):
    qs = [question("s", "singularities", rows="vx,vy")]
    _, got, data = self_check(run, tmp_path, qs, {"s": answer})
    check = data["submissions"][0]["questions"][0]
    assert got == {"s": "wrong"} and says in check["message"]
    q2 = check["point"]["q"]["q2"]
    # a missed point is singular (sin q2 = 0); an unsound point is not
    assert (abs(math.sin(q2)) < 1e-9) == (says == "misses")


def test_singularities_scara_and_bad_answers(run, tmp_path):
    qs = [question("s", "singularities", robot=str(ROOT / "examples" / "scara.yaml"), rows="vx,vy,vz,wz")]
    assert self_check(run, tmp_path, qs, {"s": ["q2 = 0", "q2 = pi"]})[1] == {"s": "correct"}
    assert self_check(run, tmp_path, qs, {"s": ["q2 = 0", "d3 = 0.1"]})[1] == {"s": "wrong"}
    for bad in (["q2 > 0"], [1], "q2 = 0 = 1", ["q9 = 0"]):
        assert self_check(run, tmp_path, qs, {"s": bad})[1] == {"s": "invalid"}, bad


# Corke's Puma 560: the wrist centre in the arm's plane is x' = a2 c2 + a3 c23 − d4 s23,
# z' = a2 s2 + a3 s23 + d4 c23; det ∂(x', z')/∂(q2, q3) = a2 (a3 s3 + d4 c3) (elbow),
# x' = 0 puts the wrist centre over the shoulder (shoulder), sin q5 = 0 lines up the wrist
# axes z3, z5 (wrist).
A2, A3, D4 = 0.4318, 0.0203, 0.4318
PUMA = {"wrist": "sin(q5) = 0", "elbow": f"{A3}*sin(q3) + {D4}*cos(q3) = 0",
        "shoulder": f"{A2}*cos(q2) + {A3}*cos(q2+q3) - {D4}*sin(q2+q3) = 0"}


def test_singularities_puma(run, tmp_path):
    qs = [question("s", "singularities", robot="puma560")]
    _, got, data = self_check(run, tmp_path, qs, {"s": list(PUMA.values())})
    assert got == {"s": "correct"}
    assert len(data["submissions"][0]["questions"][0]["expected"]) >= 3  # jaccli.singular's families
    for left_out in PUMA:
        answer = [c for k, c in PUMA.items() if k != left_out]
        assert self_check(run, tmp_path, qs, {"s": answer})[1] == {"s": "wrong"}, left_out
    sign = {**PUMA, "elbow": f"{A3}*sin(q3) - {D4}*cos(q3) = 0"}
    assert self_check(run, tmp_path, qs, {"s": list(sign.values())})[1] == {"s": "wrong"}


def test_singularities_of_a_redundant_arm_with_and(run, tmp_path):
    """Planar 3R, rows vx, vy: J_v (2×3) drops to rank 1 only when the origins and the tip
    are collinear, q2 and q3 each 0 or π."""
    qs = [question("s", "singularities", robot="planar-3r", rows="vx,vy")]
    right = [f"q2 = {a} and q3 = {b}" for a in ("0", "pi") for b in ("0", "pi")]
    assert self_check(run, tmp_path, qs, {"s": right})[1] == {"s": "correct"}
    assert self_check(run, tmp_path, qs, {"s": right[:3]})[1] == {"s": "wrong"}  # misses one
    _, got, data = self_check(run, tmp_path, qs, {"s": right + ["q2 = 0"]})  # q3 free: not singular
    assert got == {"s": "wrong"} and "not singular" in data["submissions"][0]["questions"][0]["message"]
    assert self_check(run, tmp_path, qs, {"s": ["sin(q2) = 0 and q3 = 0"]})[1] == {"s": "invalid"}


# ---------------------------------------------------------------- numbers: shapes, tolerances, malformed answers


def test_tolerances_file_question_and_command_line(run, tmp_path):
    T = fk_2r(1, 1, 0.3, 0.4)
    rounded = np.round(T, 2).tolist()  # entry error up to 5e-3
    qs = [question("T", "fk", q=[0.3, 0.4])]
    path = write(tmp_path, "hw.json", {"questions": qs, "answers": {"T": rounded}})
    assert grade_json(run, path)[0] == 1  # default rtol = atol = 1e-3
    assert grade_json(run, path, "--atol", "1e-2")[0] == 0
    path = write(tmp_path, "hw.json", {"questions": [{**qs[0], "atol": 1e-2}], "answers": {"T": rounded}})
    code, data = grade_json(run, path)
    assert code == 0 and data["questions"][0]["atol"] == 1e-2
    path = write(tmp_path, "hw.json", {"atol": 1e-2, "questions": qs, "answers": {"T": rounded}})
    assert grade_json(run, path)[0] == 0
    assert grade_json(run, path, "--atol", "1e-4")[0] == 1  # the command line wins


def test_rtol_is_relative_to_the_expected_value(run, tmp_path):
    """|given − expected| ≤ atol + rtol·|expected| (the documented rule), with rtol = 0.5,
    atol = 0 on the lecture's det J_v = L1 L2 sin q2: 0.55 and 1.45 times the right value
    pass, 0.45 and 1.55 times do not, and neither does 1.9 times (which a tolerance
    relative to the given value, 0.5·1.9 ≥ 0.9, would pass)."""
    q = [0.2, 1.0]
    det = math.sin(q[1])  # L1 = L2 = 1
    for factor, verdict in [(1.0, "correct"), (0.55, "correct"), (1.45, "correct"),
                            (0.45, "wrong"), (1.55, "wrong"), (1.9, "wrong"), (-1.0, "wrong")]:
        qs = [question("det", "det", q=q, rows="vx,vy", rtol=0.5, atol=0)]
        path = write(tmp_path, "hw.json", {"questions": qs, "answers": {"det": factor * det}})
        code, data = grade_json(run, path)
        assert verdicts(data) == {"det": verdict}, factor
        assert code == (0 if verdict == "correct" else 1)
    qs = [question("det", "det", q=q, rows="vx,vy", atol=0)]
    path = write(tmp_path, "hw.json", {"questions": qs, "answers": {"det": 1.45 * det}})
    assert grade_json(run, path)[0] == 1 and grade_json(run, path, "--rtol", "0.5")[0] == 0


@pytest.mark.parametrize("answer, verdict, says", [
    ([[1, 0], [0, 1]], "wrong", "wrong shape: expected 4×4, got 2×2"),
    (1.0, "wrong", "wrong shape: expected 4×4, got a single number"),
    ([[1, 0, 0, 0], [0, 1, 0]], "invalid", "rows of different lengths"),
    ([[True, 0, 0, 0]] * 4, "invalid", "expected a number"),
    ({"a": 1}, "invalid", "answers.T"),  # not an answer at all: that question is invalid, not the file
    ("sin(q1", "invalid", "expected ')'"),
    ("L3*sin(q1)", "invalid", "unknown name 'L3'"),
    ("__import__('os').system('true')", "invalid", "unexpected character"),
])
def test_malformed_answers(run, tmp_path, answer, verdict, says):
    qs = [question("T", "fk", q=[0.3, 0.4])]
    path = write(tmp_path, "hw.json", {"questions": qs, "answers": {"T": answer}})
    code, data = grade_json(run, path)
    check = data["submissions"][0]["questions"][0]
    assert code == 1 and check["verdict"] == verdict and says in check["message"]


def test_singular_answers(run, tmp_path):
    qs = [question("a", "singular", q=[0.3, 0.0], rows="vx,vy"), question("b", "singular", q=[0.3, 0.5], task="planar"),
          question("c", "singular", q=["pi/3", "pi"], rows="vx,vy")]
    assert self_check(run, tmp_path, qs, {"a": True, "b": False, "c": True})[1] == \
        {"a": "correct", "b": "correct", "c": "correct"}
    assert self_check(run, tmp_path, qs, {"a": False, "b": True, "c": "yes"})[1] == \
        {"a": "wrong", "b": "wrong", "c": "invalid"}


def test_numeric_answer_without_q_and_missing_answers(run, tmp_path):
    qs = [question("det", "det", rows="vx,vy"), question("T", "fk", q=[0, 0])]
    _, got, data = self_check(run, tmp_path, qs, {"det": 0.5, "extra": 1})
    assert got == {"det": "invalid", "T": "missing"}
    assert "answer with an expression in q1, q2" in data["submissions"][0]["questions"][0]["message"]
    assert data["submissions"][0]["unknown_answers"] == ["extra"]


# ---------------------------------------------------------------- many submissions, csv, exit codes


def test_many_submissions_csv_and_a_broken_file(run, tmp_path):
    qs = [question("det", "det", rows="vx,vy", points=2), question("T", "fk", q=[0, 0])]
    task = write(tmp_path, "hw.json", {"questions": qs})
    T0 = fk_2r(1, 1, 0, 0)
    subs = [write(tmp_path, "alice.json", {"student": "Alice", "answers": {"det": "L1*L2*sin(q2)", "T": T0}}),
            write(tmp_path, "bob.json", {"answers": {"det": "L1*L2*cos(q2)", "T": T0}})]
    broken = tmp_path / "carol.yaml"
    broken.write_text("answers: {det: [1, 2\n")
    notmap = write(tmp_path, "dave.json", [1, 2])
    noans = write(tmp_path, "erin.json", {"student": "Erin"})
    out = tmp_path / "grades.csv"
    res = run("grade", task, *subs, broken, notmap, noans, "--csv", out)
    assert res.exit_code == 2
    assert "alice.json" in res.stdout and "Summary: 5 submissions" in res.stdout
    for name in ("carol.yaml", "dave.json", "erin.json"):
        assert name in res.stdout
        assert any(line.startswith(f"Error: {tmp_path / name}") for line in res.stderr.splitlines())
    assert "Summary: 5 submissions: 2 graded, 3 not graded" in res.stdout
    rows = list(csv.reader(out.read_text().splitlines()))
    assert rows[0] == ["name", "file", "det", "T", "total", "max_points", "status"]
    assert rows[1] == ["Alice", subs[0], "2", "1", "3", "3", "graded"]  # the file's student: as the name
    assert rows[2] == ["bob", subs[1], "0", "1", "1", "3", "graded"]  # no student: the file's stem
    assert rows[3][:5] == ["carol", str(broken), "", "", ""] and len(rows) == 6
    for row, name in zip(rows[3:], ("carol.yaml:2", "dave.json", "erin.json")):  # not graded, with the reason
        assert row[-1].startswith("not graded: ") and name in row[-1] and row[-3] == ""
    code, data = grade_json(run, task, *subs, broken)
    assert code == 2 and [s["status"] for s in data["submissions"]] == ["graded", "graded", "not graded"]
    assert "carol.yaml:2" in data["submissions"][2]["error"]
    assert data["summary"] == {"submissions": 3, "graded": 2, "not_graded": 1, "all_correct": 1, "errors": 1,
                               "max_points": 3}
    assert grade_json(run, task, subs[0])[0] == 0
    assert grade_json(run, task, *subs)[0] == 1


def test_one_unreadable_submission_keeps_its_csv_row(run, tmp_path):
    qs = [question("det", "det", rows="vx,vy")]
    task = write(tmp_path, "hw.json", {"questions": qs})
    good = write(tmp_path, "ann.json", {"student": "Ann", "answers": {"det": "L1*L2*sin(q2)"}})
    bad = tmp_path / "ben.yaml"
    bad.write_text("student: Ben\nanswers: [\n")
    out = tmp_path / "grades.csv"
    res = run("grade", task, good, bad, "--csv", out)
    assert res.exit_code == 2 and "Summary: 2 submissions: 1 graded, 1 not graded" in res.stdout
    rows = list(csv.reader(out.read_text().splitlines()))
    assert rows[1] == ["Ann", good, "1", "1", "1", "graded"]
    assert rows[2][1:4] == [str(bad), "", ""] and rows[2][5].startswith(f"not graded: {bad}")


def test_degree_questions_show_values_and_points_in_degrees(run, tmp_path):
    # the wrist's ZYZ angles are its joint angles (README of wrist.yaml): expected (30°, 50°, -20°)
    qs = [question("e", "euler_zyz", robot=WRIST, q=[30, 50, -20], unit="deg"),
          question("J", "jacobian", q=[30, 45], unit="deg", parameters={"L1": 1, "L2": 0.5})]
    swapped = [["-L1*sin(q1) - L2*sin(q1+q2)", "-L2*sin(q1+q2)"], ["L1*cos(q1+q2) + L2*cos(q1)", "L2*cos(q1+q2)"],
               [0, 0], [0, 0], [0, 0], [1, 1]]
    answers = {"e": [31, 50, -20], "J": swapped}
    code, got, data = self_check(run, tmp_path, qs, answers)
    assert got == {"e": "wrong", "J": "wrong"}
    e, J = data["submissions"][0]["questions"]
    assert e["given"] == [31, 50, -20] and np.allclose(e["expected"], [30, 50, -20])
    assert J["message"].startswith("wrong at q1 = 30°, q2 = 45° (L1 = 1, L2 = 0.5)")
    assert np.allclose(list(J["point"]["q"].values()), np.radians([30, 45]))  # JSON points stay in radians
    path = write(tmp_path, "hw.json", {**TIGHT, "questions": qs, "answers": answers})
    table = run("grade", path, "--allow-paths").stdout
    assert "expected [30, 50, -20]" in table and "given    [31, 50, -20]" in table
    assert "q1 = 30°, q2 = 45°" in table
    # an expression answer to a degree question: evaluated in radians, shown in degrees
    qs = [question("e", "euler_zyz", robot=WRIST, unit="deg")]
    _, got, data = self_check(run, tmp_path, qs, {"e": ["q1 + 0.1", "q2", "q3"]})
    c = data["submissions"][0]["questions"][0]
    q = np.array(list(c["point"]["q"].values()))
    assert got == {"e": "wrong"} and np.allclose(c["given"], np.degrees(q + [0.1, 0, 0]))
    assert "°" in c["message"]


@pytest.mark.parametrize("change, says", [
    ({"quantity": "torque"}, "questions[0].quantity"),
    ({"quantity": "tau"}, "'wrench' is a required property"),
    ({"robot": "no-such-robot"}, "no such file or built-in robot"),
    ({"q": [1, 2, 3]}, "got 3 values, but Planar 2R needs 2"),
    ({"q": [0, "1 +"]}, "(q2)"),
    ({"rows": "vx"}, "needs a square J_rows: 1 rows for 2 joints"),
    ({"rows": "vq,vx"}, "unknown row 'vq'"),
    ({"wrench": [0, 0, 0, 0, 0, 0]}, "det does not take wrench"),
    ({"parameters": {"L9": 1}}, "has no parameter 'L9'"),
    ({"points": -1}, "questions[0].points"),
    ({"quantity": "qdot", "twist": [1, 0], "damping": 0}, "damping must be > 0"),
    ({"quantity": "twist", "qdot": [1, 0], "rows": None, "point": [1, 0]}, "questions[0].point"),
])
def test_bad_assignments(run, tmp_path, change, says):
    q = {**question("det", "det", rows="vx,vy", q=[0, 0]), **change}
    path = write(tmp_path, "hw.json", {"questions": [q], "answers": {"det": 0}})
    res = run("grade", path)
    assert res.exit_code == 2 and res.stderr.startswith("Error: ") and says in res.stderr, res.stderr


def test_bad_files_and_usage(run, tmp_path):
    res = run("grade", tmp_path / "none.yaml")
    assert res.exit_code == 2 and "no such file" in res.stderr
    path = write(tmp_path, "hw.json", {"questions": [question("T", "fk", q=[0, 0])]})
    res = run("grade", path)
    assert res.exit_code == 2 and "no 'answers' to self-check" in res.stderr
    path = write(tmp_path, "only.json", {"answers": {"T": 1}})
    res = run("grade", path)
    assert res.exit_code == 2 and "no 'questions'" in res.stderr
    dup = write(tmp_path, "dup.json", {"questions": [question("T", "fk"), question("T", "det", rows="vx,vy")]})
    assert "used twice" in run("grade", dup).stderr
    res = run("grade", path, "--rtol", "-1")
    assert res.exit_code == 2


def test_robot_path_relative_to_the_assignment(run, tmp_path):
    sub = tmp_path / "hw"
    sub.mkdir()
    (sub / "arm.yaml").write_text((ROOT / "examples" / "planar-2r.yaml").read_text())
    path = write(sub, "hw.json", {"questions": [question("T", "fk", robot="arm.yaml", q=[0, 0])],
                                  "answers": {"T": fk_2r(1, 1, 0, 0)}})
    assert grade_json(run, path)[0] == 0


def test_random_points_are_seeded_and_vary_parameters():
    task = grading.Assignment("x", [], None)
    assert task.questions == []
    q = grading.Question("J", "planar-2r", {"L2": "0.5"}, None, "rad", "jacobian",
                         {"frame": "base", "rows": [0, 1, 2, 3, 4, 5]}, 1, 1e-3, 1e-3)
    a = grading.samples(q, 0)
    q._cache.clear()
    b = grading.samples(q, 0)
    assert all(np.array_equal(x.Q, y.Q) for x, y in zip(a, b))
    assert a[0].parameters == {"L1": 1.0, "L2": 0.5}
    assert len({x.parameters["L1"] for x in a}) == grading.PARAMETER_DRAWS
    for s in a:  # the expected values at each draw are the 2R closed form at that draw
        L1, L2 = s.parameters["L1"], s.parameters["L2"]
        assert np.allclose(s.expected, [j_2r(L1, L2, *qq) for qq in s.Q])
    held = grading.samples(q, 0, vary=False)
    assert all(s.parameters == {"L1": 1.0, "L2": 0.5} for s in held)
    assert len({s.Q[1, 0] for s in held}) == grading.PARAMETER_DRAWS  # new configurations each time


def test_generated_schema_module_matches_the_schema_file():
    """Run `python tests/tools/gen_assignment_schema.py` after editing schemas/assignment.schema.json."""
    from jaccli._assignment_schema import SCHEMA

    assert SCHEMA == json.loads((ROOT / "schemas" / "assignment.schema.json").read_text())


def test_help_has_examples_that_run(run):
    res = run("grade", "--help")
    assert res.exit_code == 0 and "Examples:" in res.stdout and "Exit status" in res.stdout
    examples = res.stdout.split("Examples:")[1].split("Options:")[0]
    assert "jaccli grade examples/grade/assignment.yaml\n" in examples
    assert run("grade", EXAMPLE / "assignment.yaml").exit_code == 0


def test_yaml_with_numeric_ids_and_expression_q(run, tmp_path):
    path = tmp_path / "hw.yaml"
    path.write_text(
        "questions:\n"
        "  - {id: 1, robot: planar-2r, q: [pi/6, 90deg], quantity: det, rows: [vx, vy], rtol: 1e-9, atol: 1e-9}\n"
        "answers:\n"
        "  1: sin(pi/2)   # L1 L2 sin q2 with L1 = L2 = 1\n")
    code, data = grade_json(run, path)
    assert code == 0 and data["questions"][0]["id"] == "1" and data["questions"][0]["rtol"] == 1e-9


@pytest.mark.parametrize("depth, says, code", [(3000, "nested too deeply", 2), (50, "nested more than 10 levels", 1)])
def test_deeply_nested_submission(run, tmp_path, depth, says, code):
    """Too deep for YAML to parse: the file is bad input (exit 2). Deep but parsed: that
    one answer is invalid and the rest is graded (exit 1)."""
    sub = tmp_path / "deep.yaml"
    sub.write_text("answers:\n  T: " + "[" * depth + "1" + "]" * depth + "\n")
    res = run("grade", EXAMPLE / "assignment.yaml", sub, "--json")
    assert res.exit_code == code and "Traceback" not in res.stderr
    if code == 2:
        assert says in res.stderr
    else:
        checks = json.loads(res.stdout)["submissions"][0]["questions"]
        assert [c["verdict"] for c in checks if c["id"] == "T"] == ["invalid"]
        assert says in checks[0]["message"] and {c["verdict"] for c in checks[1:]} == {"missing"}


URDF_2R = """<robot name="two_link">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tcp"/><link name="other"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>
  <joint name="tool" type="fixed"><parent link="l2"/><child link="tcp"/><origin xyz="0.5 0 0"/></joint>
  <joint name="side" type="fixed"><parent link="l1"/><child link="other"/><origin xyz="0 1 0"/></joint>
</robot>
"""


def test_urdf_robot_with_tip(run, tmp_path):
    (tmp_path / "arm.urdf").write_text(URDF_2R)
    q = [0.4, -1.3]
    qs = [question("T", "fk", robot="arm.urdf", tip="tcp", q=q),
          question("J", "jacobian", robot="arm.urdf", tip="tcp", rows="vx,vy"),
          question("s", "singularities", robot="arm.urdf", tip="tcp", rows="vx,vy")]
    answers = {"T": fk_2r(1, 0.5, *q), "J": [["-sin(j1) - 0.5*sin(j1+j2)", "-0.5*sin(j1+j2)"],
                                              ["cos(j1) + 0.5*cos(j1+j2)", "0.5*cos(j1+j2)"]],
               "s": "sin(j2) = 0"}
    code, got, _ = self_check(run, tmp_path, qs, answers)
    assert code == 0 and set(got.values()) == {"correct"}, got
    for tip, says in (("other", "needs 1 joint value (j1)"), ("nowhere", "nowhere")):
        qs[0]["tip"] = tip
        res = run("grade", write(tmp_path, "hw.json", {"questions": qs, "answers": answers}))
        assert res.exit_code == 2 and "questions[0] (T)" in res.stderr and says in res.stderr


def test_csv_that_cannot_be_written(run, tmp_path):
    res = run("grade", EXAMPLE / "assignment.yaml", "--csv", tmp_path / "no-such-dir" / "g.csv")
    assert res.exit_code == 2 and "--csv" in res.stderr and "cannot write" in res.stderr
    assert run("grade", EXAMPLE / "assignment.yaml", "--csv", tmp_path).exit_code == 2  # a directory


def _big_value(kind, n):
    return {f"key{i}": "x" * 20 for i in range(n)} if kind == "mapping" else ["x" * 20] * n


@pytest.mark.parametrize("where", ["whole file", "answers", "an answer", "questions"])
@pytest.mark.parametrize("kind", ["mapping", "list"])
@pytest.mark.parametrize("n", [5, 400])
def test_a_large_value_in_the_wrong_place_is_named_by_its_shape(run, tmp_path, where, kind, n):
    """A schema message never copies a large misplaced value (a robot file given as a
    submission printed the whole file on one line); it names the place and the shape."""
    value = _big_value(kind, n)
    doc = {"whole file": value if kind == "mapping" else {"student": "A", "answers": value},
           "answers": {"student": "A", "answers": value},
           "an answer": {"student": "A", "answers": {"Q1": value if kind == "mapping" else {"k": value}}},
           "questions": {"questions": [value]}}[where]
    if where == "whole file" and kind == "list":
        doc = {"student": "A", "answers": {"Q1": [value]}}
    (tmp_path / "sub.yaml").write_text(yaml.safe_dump(doc))
    res = run("grade", "examples/grade/assignment.yaml", tmp_path / "sub.yaml")
    assert res.exit_code in (1, 2)  # 2: the file is refused; 1: questions answered wrongly
    for line in res.stderr.splitlines() + res.stdout.splitlines():
        assert "x" * 20 not in line, line
        assert len(line) < 1500, line  # five problems with a long temporary path at most
    assert "sub.yaml" in res.stderr + res.stdout


def test_a_robot_file_given_as_a_submission_says_what_a_submission_needs(run):
    res = run("grade", "examples/grade/assignment.yaml", "examples/puma560.yaml")
    assert res.exit_code == 2
    assert "'answers' mapping (a submission)" in res.stderr
    assert "Puma" not in res.stderr and len(res.stderr) < 600


def test_a_long_hostile_answer_is_shortened_in_its_message(run, tmp_path):
    """A 1 201-character answer is quoted by its first 40 and last 8 characters and its
    length, however many times the message names it, for every kind of answer."""
    long = "x" * 1200 + "y"
    qs = [question("a", "singular", q=[0.3, 0.0], rows="vx,vy"), question("b", "singularities", rows="vx,vy"),
          question("c", "det", q=[0.3, 0.5], rows="vx,vy"), question("d", "jacobian", q=[0.3, 0.5])]
    answers = {"a": long, "b": [long], "c": "q1+" + long, "d": [[long, "1"], ["1", "1"]]}
    code, got, data = self_check(run, tmp_path, qs, answers)
    assert got == dict.fromkeys("abcd", "invalid")
    for check in data["submissions"][0]["questions"]:
        message = check["message"]
        assert len(message) < 300 and "x" * 41 not in message, message
        assert "'" + "x" * 40 + "…" + "x" * 7 + "y' (1201 characters)" in message or \
               "'q1+" + "x" * 37 + "…" in message, message
