"""LaTeX that pastes: every command's --format latex is one align* (amsmath), each block or
named row an equation after a comment with its title, scalars as scalars, no blank line
inside; and it compiles with pdflatex when pdflatex is installed (Debian:
texlive-latex-base, which .ci/run installs when it can)."""

import re
import shutil
import subprocess

import pytest

from test_tables import ROBOT_12

COMMANDS = [
    ["fk", "planar-2r", "-q", "30,45", "--deg", "--all"],
    ["jacobian", "panda", "-q", "0,-45,0,-135,0,90,45", "--deg"],
    ["jacobian", "puma560", "-q", "0,45,-45,0,30,0", "--deg", "--analytic", "zyz"],
    ["jacobian", "TWELVE", "-q", ",".join(["0.3"] * 12)],
    ["singularities", "puma560", "-q", "0,45,-45,0,30,0", "--deg"],
    ["singularities", "planar-2r", "-q", "30,0", "--deg", "--rows", "vx,vy"],
    ["singularities", "planar-2r", "--rows", "vx,vy", "--grid", "q1,q2", "--steps", "12"],
    ["singularities", "planar-2r", "--rows", "vx,vy", "--search", "--samples", "40"],
    ["statics", "puma560", "-q", "0,45,-45,0,30,0", "--deg", "--wrench", "0,0,-10,0,0,0", "--method", "both",
     "--gravity"],
    ["statics", "planar-2r", "-q", "30,45", "--deg", "--wrench", "1,2,0,0,0,0"],
    ["velocity", "planar-2r", "-q", "30,45", "--deg", "--qdot", "1,0.5"],
    ["velocity", "planar-2r", "-q", "30,45", "--deg", "--twist", "-1,0", "--rows", "vx,vy"],
    ["path", "planar-2r", "-q", "-1,2", "--deg", "--velocity", "-1,0", "--rows", "vx,vy", "--duration", "1",
     "--steps", "8"],
    ["euler-zyz", "--matrix", "0,-1,0, 0,0,-1, 1,0,0", "--deg"],
    ["euler-zyz", "--matrix", "0,-1,0, 1,0,0, 0,0,1", "--deg"],
    ["euler-zyz", "--angles", "30,45,60", "--deg", "--homogeneous"],
    ["fk", "scara", "--symbolic", "--short"],
    ["jacobian", "planar-2r", "--symbolic"],
    ["jacobian", "planar-2r", "-q", "30,45", "--deg", "--rows", "vx,vy"],
    ["singularities", "planar-2r", "--rows", "vx,vy", "--symbolic"],
    ["statics", "planar-2r", "--symbolic", "--wrench-frame", "tool", "--short"],
    ["jacobian", "planar-2r", "--batch", "-"],
    ["ik", "planar-2r", "--xyz", "1,1,0", "--rows", "vx,vy", "--all"],
    ["ik", "puma560", "--xyz", "0.4,0.2,0.3", "--rpy", "0,90,0", "--deg"],
]


def latex_of(run, tmp_path, args):
    args = [str(tmp_path / "twelve.yaml") if a == "TWELVE" else a for a in args]
    (tmp_path / "twelve.yaml").write_text(ROBOT_12)
    if "--symbolic" in args:
        pytest.importorskip("sympy")
    res = run(*args, "--format", "latex", input="0.1,0.2\n0.3,0.4\n" if "--batch" in args else None)
    assert res.exit_code == 0, res.stderr
    return res.stdout


@pytest.mark.parametrize("args", COMMANDS, ids=[" ".join(a[:2] + a[-2:]) for a in COMMANDS])
def test_latex_is_one_labelled_align_per_result(run, tmp_path, args):
    text = latex_of(run, tmp_path, args)
    lines = text.splitlines()
    assert lines[0] == "% needs \\usepackage{amsmath} (align*, bmatrix)"
    assert sum("amsmath" in line for line in lines) == 1  # said once, a batch too
    envs = re.findall(r"\\begin\{align\*\}(.*?)\\end\{align\*\}", text, re.S)
    assert len(envs) == (2 if "--batch" in args else 1)
    for env in envs:
        assert "\n\n" not in env.strip("\n")  # no blank line inside an environment
        equations = [e for e in re.split(r"\\\\\n(?=%)", env.strip("\n"))]
        for eq in equations:  # each equation: a comment with its title, then SYMBOL &= value
            comment, first = eq.split("\n")[:2]
            assert comment.startswith("% ") and len(comment) > 3
            assert re.match(r"^\S.* &= ", first), first
    # a scalar is never a 1x1 matrix
    assert not re.search(r"\\begin\{bmatrix\}\n  [^&\n]*\n\\end\{bmatrix\}", text)
    outside = re.sub(r"\\begin\{align\*\}.*?\\end\{align\*\}", "", text, flags=re.S)
    assert all(line.startswith(("%", "\\setcounter")) for line in outside.splitlines() if line.strip())


def test_measures_and_torques_are_named(run, tmp_path):
    text = latex_of(run, tmp_path, ["singularities", "puma560", "-q", "0,45,-45,0,30,0", "--deg"])
    for symbol in (r"\det J_s &= ", "w &= ", r"\kappa &= ", r"\sigma_{\min} &= ", r"\sigma &= \begin{bmatrix}"):
        assert symbol in text
    assert "m &= " not in text and "m = " not in text
    text = latex_of(run, tmp_path, ["singularities", "planar-2r", "-q", "30,0", "--deg", "--rows", "vx,vy"])
    assert "\\kappa &= \\infty" in text
    text = latex_of(run, tmp_path, COMMANDS[3])
    assert "\\setcounter{MaxMatrixCols}{12}" in text  # amsmath stops at 10 columns otherwise


def test_euler_angles_in_degrees_have_a_degree_sign(run, tmp_path):
    """euler-zyz --deg: each solution in the LaTeX is [φ θ ψ]^\\circ (-90, 90, 180 and 90,
    -90, 0 for this R); in radians none has a degree sign."""
    args = ["euler-zyz", "--matrix", "0,-1,0, 0,0,-1, 1,0,0"]
    text = latex_of(run, tmp_path, [*args, "--deg"])
    found = re.findall(r"&= \\begin\{bmatrix\}\n  (.*)\n\\end\{bmatrix\}(\^\\circ)?", text)
    assert found == [("-90 & 90 & 180", "^\\circ"), ("90 & -90 & 0", "^\\circ")]
    assert "circ" not in latex_of(run, tmp_path, args)


PDFLATEX = shutil.which("pdflatex")


@pytest.mark.skipif(PDFLATEX is None, reason="pdflatex is not installed (Debian: texlive-latex-base)")
@pytest.mark.parametrize("args", COMMANDS, ids=[" ".join(a[:2] + a[-2:]) for a in COMMANDS])
def test_latex_compiles(run, tmp_path, args):
    text = latex_of(run, tmp_path, args)
    doc = tmp_path / "paste.tex"
    doc.write_text("\\documentclass{article}\n\\usepackage{amsmath}\n\\begin{document}\n" + text
                   + "\\end{document}\n")
    res = subprocess.run([PDFLATEX, "-interaction=nonstopmode", "-halt-on-error", "-no-shell-escape", doc.name],
                         cwd=tmp_path, capture_output=True, text=True, timeout=120)
    errors = [line for line in res.stdout.splitlines() if line.startswith("!")]
    assert res.returncode == 0 and not errors, errors or res.stdout[-2000:]
    assert (tmp_path / "paste.pdf").stat().st_size > 1000
