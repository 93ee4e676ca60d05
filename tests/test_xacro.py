"""xacro robots (jaccli/xacrofile.py): a workspace-style package read as documented, and
hostile files, generated, that must end in one ``Error:`` line in seconds without running
code, reading files outside the packages or reading the environment."""

from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytest.importorskip("xacro")

from jaccli.cli import main  # noqa: E402

FEW = settings(max_examples=20, derandomize=True, deadline=None,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'

# A planar 2R arm: tip x = L1 cos q1 + L2 cos(q1 + q2), y = L1 sin q1 + L2 sin(q1 + q2).
ARM = f"""<?xml version="1.0"?>
<robot name="arm" {NS}>
  <xacro:arg name="L1" default="0.5"/>
  <xacro:include filename="$(find arm_description)/urdf/macros.xacro"/>
  <xacro:property name="cfg" value="${{xacro.load_yaml('$(find arm_description)/config/arm.yaml')}}"/>
  <link name="base"/>
  <xacro:link_with_joint name="j1" parent="base" child="upper" x="0"/>
  <xacro:link_with_joint name="j2" parent="upper" child="fore" x="$(arg L1)"/>
  <link name="tip"/>
  <joint name="tool" type="fixed"><parent link="fore"/><child link="tip"/>
    <origin xyz="${{cfg['L2']}} 0 0"/></joint>
</robot>
"""
MACROS = f"""<?xml version="1.0"?>
<robot {NS}>
  <xacro:macro name="link_with_joint" params="name parent child x">
    <link name="${{child}}"/>
    <joint name="${{name}}" type="revolute"><parent link="${{parent}}"/><child link="${{child}}"/>
      <origin xyz="${{x}} 0 0"/><axis xyz="0 0 1"/>
      <limit lower="${{-pi}}" upper="${{pi}}" effort="1" velocity="1"/></joint>
  </xacro:macro>
</robot>
"""


def run(*args, input=None):
    return CliRunner().invoke(main, [str(a) for a in args], input=input, catch_exceptions=False)


def workspace(tmp_path, L2="0.3"):
    """ws/src/arm_description as ROS lays it out: package.xml, urdf/, config/."""
    pkg = tmp_path / "ws" / "src" / "arm_description"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "config").mkdir()
    (pkg / "package.xml").write_text("<package><name>arm_description</name></package>")
    (pkg / "urdf" / "arm.urdf.xacro").write_text(ARM)
    (pkg / "urdf" / "macros.xacro").write_text(MACROS)
    (pkg / "config" / "arm.yaml").write_text(f"L2: {L2}\n")
    return pkg


def tip_xy(res):
    assert res.exit_code == 0, res.stderr
    T = np.array(json.loads(res.stdout)["T"])
    return T[:2, 3]


def planar(L1, L2, q1, q2):
    return np.array([L1 * math.cos(q1) + L2 * math.cos(q1 + q2), L1 * math.sin(q1) + L2 * math.sin(q1 + q2)])


def test_a_workspace_package_reads_as_documented(tmp_path):
    pkg = workspace(tmp_path)
    robot = pkg / "urdf" / "arm.urdf.xacro"
    q = (0.3, -0.8)
    assert np.allclose(tip_xy(run("fk", robot, "-q", "0.3,-0.8", "--json")), planar(0.5, 0.3, *q))
    assert np.allclose(tip_xy(run("fk", robot, "-q", "0.3,-0.8", "--json", "--xacro-arg", "L1:=1.25")),
                       planar(1.25, 0.3, *q))
    # --base/--tip on the expanded URDF
    res = run("fk", robot, "--base", "upper", "--tip", "tip", "-q", "0.7", "--json")
    assert np.allclose(tip_xy(res), [0.5 + 0.3 * math.cos(0.7), 0.3 * math.sin(0.7)])
    # info lists the arguments with their values
    res = run("info", robot, "--xacro-arg", "L1:=2")
    assert res.exit_code == 0, res.stderr
    assert "Xacro arguments: L1 = '2' (--xacro-arg; default '0.5')" in res.stdout
    assert json.loads(run("info", robot, "--json").stdout)["xacro_args"] == {"L1": "0.5"}


def test_a_file_moved_out_of_its_tree_needs_package(tmp_path):
    pkg = workspace(tmp_path)
    alone = tmp_path / "elsewhere"
    alone.mkdir()
    moved = alone / "arm.urdf.xacro"
    moved.write_text(ARM)
    res = run("fk", moved, "-q", "0,0", "--json")
    assert res.exit_code == 2 and len(res.stderr.splitlines()) == 1, res.stderr
    for word in ("$(find arm_description)", "no package 'arm_description'", "--package arm_description=PATH"):
        assert word in res.stderr, res.stderr
    res = run("fk", moved, "-q", "0.3,-0.8", "--json", "--package", f"arm_description={pkg}")
    assert np.allclose(tip_xy(res), planar(0.5, 0.3, 0.3, -0.8))


def test_ros_package_path_finds_a_package(tmp_path, monkeypatch):
    pkg = workspace(tmp_path)
    alone = tmp_path / "elsewhere"
    alone.mkdir()
    (alone / "arm.urdf.xacro").write_text(ARM)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(pkg.parent))
    assert np.allclose(tip_xy(run("fk", alone / "arm.urdf.xacro", "-q", "0.3,-0.8", "--json")),
                       planar(0.5, 0.3, 0.3, -0.8))


def test_the_cache_sees_an_edited_yaml_file(tmp_path):
    pkg = workspace(tmp_path)
    robot = pkg / "urdf" / "arm.urdf.xacro"
    assert np.allclose(tip_xy(run("fk", robot, "-q", "0,0", "--json")), [0.8, 0])
    assert np.allclose(tip_xy(run("fk", robot, "-q", "0,0", "--json")), [0.8, 0])  # from the cache
    (pkg / "config" / "arm.yaml").write_text("L2: 0.7\n")
    assert np.allclose(tip_xy(run("fk", robot, "-q", "0,0", "--json")), [1.2, 0])
    (pkg / "urdf" / "macros.xacro").write_text(MACROS.replace('<origin xyz="${x} 0 0"/>',
                                                              '<origin xyz="${2*x} 0 0"/>'))
    assert np.allclose(tip_xy(run("fk", robot, "-q", "0,0", "--json")), [1.7, 0])


def test_a_warm_call_does_not_expand_again(tmp_path, monkeypatch):
    from jaccli import xacrofile
    from jaccli.robotfile import load

    robot = str(workspace(tmp_path) / "urdf" / "arm.urdf.xacro")
    cold = load(robot)

    def refuse(*a, **k):
        raise AssertionError("expanded again")

    monkeypatch.setattr(xacrofile, "expand", refuse)
    warm = load(robot)
    assert warm.variables == cold.variables and warm.xacro_args == {"L1": "0.5"}
    with pytest.raises(AssertionError):
        load(robot, cache=False)


# ---------------------------------------------------------------- hostile files


def one_error(res, *says, seconds=None):
    lines = res.stderr.splitlines()
    assert res.exit_code == 2, (res.exit_code, res.stdout[-300:], res.stderr[-500:])
    assert len(lines) == 1 and lines[0].startswith("Error: "), res.stderr[-1000:]
    for word in says:
        assert word in lines[0], lines[0]
    return lines[0]


def robot_with(body: str, extra: str = "") -> str:
    return f"""<robot name="evil" {NS}>{extra}
  <link name="base"/><link name="tip"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="tip"/>
    <origin xyz="{body} 0 0"/><axis xyz="0 0 1"/></joint>
</robot>
"""


# The escape the xacro package lets through (every "__" name is in a string subscript,
# which its guard does not see): xacro.load_yaml's module globals, then open().
GLOBALS = ("python.vars(python.type(python.vars(python.type(xacro.load_yaml))['__globals__']))['__get__']"
           "(python.vars(python.type(xacro.load_yaml))['__globals__'], xacro.load_yaml)")
WRITE_MARKER = GLOBALS + "['__builtins__']['open']('MARKER', 'w').write('x')"

ESCAPES = [
    WRITE_MARKER,
    GLOBALS + "['os'].system('touch MARKER')",
    "python.vars(python)",
    "python.type(python.vars)",
    "''.__class__.__mro__[1].__subclasses__()",
    "().__class__.__base__.__subclasses__()",
    "[c for c in ().__class__.__base__.__subclasses__()]",
    "(lambda: 0)()",
    "vars()",
    "type(1)",
    "getattr(math, 'sqrt')",
    "open('MARKER', 'w').write('x')",
    "__import__('os').system('touch MARKER')",
    "'{0.__class__}'.format(1)",
    "xacro.abs_filename('x')",
    "xacro.load_yaml.__globals__",
    "math.__dict__",
    "str.mro()",
    "map(print, [1])",
    "dict(a=1)",
    "list.__subclasses__()",
    "python.map",
    "xacro.message('x')",
    "_x",
    "f'{1}'",
    "(x := 1)",
    "{1: 2}",
    "sum.__self__",
    "load_yaml.__self__",
    "math.sqrt.__self__",
]
PLACES = [
    lambda e: robot_with("${" + e + "}"),
    lambda e: robot_with("${p}", f'<xacro:property name="p" value="${{{e}}}"/>'),
    lambda e: robot_with("0", f'<xacro:macro name="m" params="v"><link name="${{v}}"/></xacro:macro>'
                              f'<xacro:m v="${{{e}}}"/>'),
    lambda e: robot_with("$(eval " + e + ")"),
    lambda e: robot_with("0", f'<xacro:if value="${{{e}}}"><link name="x"/></xacro:if>'),
]


@FEW
@given(st.sampled_from(ESCAPES), st.sampled_from(range(len(PLACES))))
def test_escape_attempts_are_refused(tmp_path_factory, expr, place):
    folder = tmp_path_factory.mktemp("evil")
    marker = folder / "MARKER"
    robot = folder / "evil.urdf.xacro"
    robot.write_text(PLACES[place](expr.replace("MARKER", str(marker))))
    t0 = time.perf_counter()
    res = run("info", robot)
    line = one_error(res, str(robot))
    assert time.perf_counter() - t0 < 5
    assert not marker.exists()
    if "$(eval" not in PLACES[place]("X"):
        assert ":" in line.split(str(robot), 1)[1][:8]  # the line of the expression is named


def test_the_xacro_package_alone_runs_the_escape(tmp_path):
    """The hostile file is real: the xacro package, unwrapped (in a process of its own),
    writes the marker; jaccli refuses the same file and writes nothing."""
    import subprocess
    import sys

    marker = tmp_path / "MARKER"
    robot = tmp_path / "evil.urdf.xacro"
    robot.write_text(robot_with("${" + WRITE_MARKER.replace("MARKER", str(marker)) + "}"))
    subprocess.run([sys.executable, "-c", f"import xacro; xacro.process({str(robot)!r})"], check=True,
                   capture_output=True)
    assert marker.exists()
    marker.unlink()
    one_error(run("info", robot), "python.*")
    assert not marker.exists()


def test_the_refusal_names_file_line_and_expression(tmp_path):
    robot = tmp_path / "evil.urdf.xacro"
    robot.write_text(robot_with("${python.vars(python)}"))
    line = one_error(run("info", robot))
    assert line.startswith(f"Error: {robot}:4: ${{python.vars(python)}}: python.*"), line


def outside_files(tmp_path):
    """A package, and a secret beside it that is no package of the robot."""
    secret = tmp_path / "private"
    secret.mkdir()
    (secret / "secret.xacro").write_text(f'<robot {NS}><link name="SECRET_LINK_NAME"/></robot>')
    (secret / "secret.yaml").write_text("x: SECRET_YAML_VALUE\n")
    pkg = tmp_path / "ws" / "evil_description"
    pkg.mkdir(parents=True)
    (pkg / "package.xml").write_text("<package><name>evil_description</name></package>")
    (pkg / "link.xacro").symlink_to(secret / "secret.xacro")
    (pkg / "link.yaml").symlink_to(secret / "secret.yaml")
    return pkg, secret


def test_includes_and_yaml_outside_the_packages_are_refused(tmp_path):
    pkg, secret = outside_files(tmp_path)
    attempts = [
        f'<xacro:include filename="{secret}/secret.xacro"/>',
        '<xacro:include filename="../../private/secret.xacro"/>',
        '<xacro:include filename="link.xacro"/>',  # a symbolic link out of the package
        f'<xacro:include filename="{secret}/*.xacro"/>',
        '<xacro:include filename="/etc/passwd"/>',
        '<xacro:include filename="/dev/zero"/>',
        f'<xacro:property name="y" value="${{xacro.load_yaml(\'{secret}/secret.yaml\')}}"/>'
        '<link name="${y.x}"/>',
        '<xacro:property name="y" value="${load_yaml(\'link.yaml\')}"/><link name="${y.x}"/>',
    ]
    for attempt in attempts:
        robot = pkg / "evil.urdf.xacro"
        robot.write_text(robot_with("0", attempt))
        res = run("info", robot, "--json")
        line = one_error(res)
        assert "SECRET" not in res.stdout + res.stderr, attempt
        assert "outside the packages" in line or "regular file" in line, line


def test_an_include_cycle_and_deep_includes_end(tmp_path):
    robot = tmp_path / "self.urdf.xacro"
    robot.write_text(robot_with("0", '<xacro:include filename="self.urdf.xacro"/>'))
    one_error(run("info", robot), "include cycle")
    a, b = tmp_path / "a.xacro", tmp_path / "b.xacro"
    a.write_text(f'<robot {NS}><xacro:include filename="b.xacro"/></robot>')
    b.write_text(f'<robot {NS}><xacro:include filename="a.xacro"/></robot>')
    robot.write_text(robot_with("0", '<xacro:include filename="a.xacro"/>'))
    one_error(run("info", robot), "include cycle")


def test_the_environment_is_never_read(tmp_path, monkeypatch):
    monkeypatch.setenv("JACCLI_TEST_SECRET", "s3cr3t-value")
    robot = tmp_path / "env.urdf.xacro"
    robot.write_text(robot_with("0", '<link name="$(env JACCLI_TEST_SECRET)"/>'))
    res = run("info", robot, "--json")
    one_error(res, "$(env JACCLI_TEST_SECRET)", "--xacro-env JACCLI_TEST_SECRET=VALUE")
    assert "s3cr3t" not in res.stdout + res.stderr
    robot.write_text(robot_with("0", '<link name="x"/><joint name="f" type="fixed"><parent link="tip"/>'
                                     '<child link="x"/><origin xyz="$(optenv JACCLI_TEST_SECRET 0.25) 0 0"/>'
                                     '</joint>'))
    res = run("info", robot, "--json")
    assert res.exit_code == 0 and "s3cr3t" not in res.stdout + res.stderr, res.stderr
    assert json.loads(res.stdout)["tool"][0][3] == 0.25
    res = run("info", robot, "--json", "--xacro-env", "JACCLI_TEST_SECRET=0.5")
    assert json.loads(res.stdout)["tool"][0][3] == 0.5


BOMBS = {
    "string doubling": "".join(f'<xacro:property name="s{i + 1}" value="${{s{i}+s{i}}}"/>' for i in range(40))
    .replace("${s0+s0}", "abab") + '<link name="${s40}"/>',
    "text doubling": '<xacro:property name="t0" value="ab"/>'
    + "".join(f'<xacro:property name="t{i + 1}" value="${{t{i}}}${{t{i}}}"/>' for i in range(40))
    + '<link name="${t40}"/>',
    "string product": '<link name="${\'a\' * 10**9}"/>',
    "power": '<link name="${9**9**9}"/>',
    "squaring": '<xacro:property name="n0" value="3"/>'
    + "".join(f'<xacro:property name="n{i + 1}" value="${{n{i}*n{i}}}"/>' for i in range(40))
    + '<link name="${n40}"/>',
    "nested lists": '<xacro:property name="b" value="${\'a\' * 1000000}"/>'
    '<link name="${str([[b] * 1000] * 1000)}"/>',
    "format of many": '<link name="${(\'%s\' * 400000) % tuple([\'abc\' * 300000] * 400000)}"/>',
    "format width": '<link name="${\'%999999999d\' % 1}"/>',
    "deep nesting": '<link name="${' + "(" * 5000 + "1" + ")" * 5000 + '}"/>',
    "recursive macro": '<xacro:macro name="m"><xacro:m/></xacro:macro><xacro:m/>',
    "fan-out macro": '<xacro:macro name="m0"><link name="x"/></xacro:macro>'
    + "".join(f'<xacro:macro name="m{i + 1}"><xacro:m{i}/><xacro:m{i}/></xacro:macro>' for i in range(30))
    + "<xacro:m30/>",
    "entity": "",
}


@pytest.mark.parametrize("name", list(BOMBS))
def test_bombs_end_in_seconds(tmp_path, name):
    robot = tmp_path / "bomb.urdf.xacro"
    text = robot_with("0", BOMBS[name])
    if name == "entity":
        text = '<!DOCTYPE r [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;">]>' + text
    robot.write_text(text)
    t0 = time.perf_counter()
    res = run("fk", robot, "-q", "0")
    one_error(res, str(robot))
    assert time.perf_counter() - t0 < 5, name


def test_dirname_is_the_file_s_folder(tmp_path):
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "offset.xacro").write_text(f'<robot {NS}><xacro:property name="x0" value="0.125"/></robot>')
    robot = tmp_path / "d.urdf.xacro"
    robot.write_text(robot_with("${x0}", '<xacro:include filename="$(dirname)/parts/offset.xacro"/>'))
    res = run("info", robot, "--json")
    assert res.exit_code == 0, res.stderr
    assert json.loads(res.stdout)["table"][0]["xyz"] == [0.125, 0, 0]


def test_xacro_is_imported_only_for_a_xacro_file_and_not_on_a_warm_call(tmp_path):
    from test_startup import modules_loaded

    assert not {"jaccli.xacrofile", "xacro"} & modules_loaded("fk", "puma560", "-q", "0,0,0,0,0,0", "--json")
    robot = str(workspace(tmp_path) / "urdf" / "arm.urdf.xacro")
    cold = modules_loaded("fk", robot, "-q", "0,0", "--json")
    assert {"jaccli.xacrofile", "xacro", "yourdfpy"} <= cold
    warm = modules_loaded("fk", robot, "-q", "0,0", "--json")
    assert "jaccli.kinematics" in warm and not {"xacro", "yourdfpy", "yaml"} & warm


def test_export_format_urdf_writes_the_expanded_urdf(tmp_path):
    from jaccli.kinematics import fk
    from jaccli.urdf import load_urdf

    robot = workspace(tmp_path) / "urdf" / "arm.urdf.xacro"
    res = run("export", robot, "--format", "urdf", "--xacro-arg", "L1:=0.9")
    assert res.exit_code == 0, res.stderr
    assert "xacro" not in res.stdout and "${" not in res.stdout and "$(" not in res.stdout
    chain = load_urdf(res.stdout, "expanded.urdf")
    assert np.allclose(fk(chain, np.array([0.3, -0.8]))[:2, 3], planar(0.9, 0.3, 0.3, -0.8))
    one_error(run("export", robot, "--format", "urdf", "--tip", "fore"), "--tip does not combine")
    one_error(run("export", "puma560", "--format", "urdf"), "not a URDF or a xacro file")


TOKENS = ["1", "2.5", "'a'", "x", "pi", "(", ")", "+", "-", "*", "/", "**", "%", "[", "]", ",", ".", "sin",
          "python", "__class__", "and", "not", "if", "else", "==", "<", "xacro", "arg", "'x'", "load_yaml",
          "lambda", ":", "for", "in", "9", "str", "len", "__import__", "vars", "type", "{", "}"]


@FEW
@given(st.lists(st.sampled_from(TOKENS), min_size=1, max_size=12))
def test_generated_expressions_give_a_value_or_one_error(tmp_path_factory, tokens):
    from jaccli.errors import InputError
    from jaccli.robotfile import Xacro, xacro_expand

    expr = " ".join(tokens)
    folder = tmp_path_factory.mktemp("gen")
    text = robot_with("0", f'<xacro:property name="x" value="2"/><link name="v${{{expr}}}"/>')
    (folder / "g.urdf.xacro").write_text(text)
    try:
        out = xacro_expand(text, str(folder / "g.urdf.xacro"), Xacro()).text
    except InputError as exc:
        assert "\n" not in exc.message and exc.message.startswith(str(folder / "g.urdf.xacro"))
    else:
        assert "<robot" in out


def test_a_xacro_on_standard_input_reads_no_file(tmp_path):
    (tmp_path / "secret.xacro").write_text(f'<robot {NS}><link name="SECRET_LINK_NAME"/></robot>')
    text = robot_with("0", f'<xacro:include filename="{tmp_path}/secret.xacro"/>')
    res = run("info", "-", "--json", input=text)
    one_error(res, "<stdin>", "standard input")
    assert "SECRET" not in res.stdout + res.stderr
    res = run("fk", "-", "-q", "0.5", "--json", input=robot_with("${2*x}", '<xacro:property name="x" value="0.25"/>'))
    assert np.allclose(tip_xy(res), [0.5, 0])


def test_find_takes_a_package_name_and_no_symbolic_link_out_of_the_tree(tmp_path):
    pkg, secret = outside_files(tmp_path)
    (pkg.parent / "private_pkg").symlink_to(secret)  # a folder named like the package, leading out
    robot = pkg / "evil.urdf.xacro"
    robot.write_text(robot_with("0", '<xacro:include filename="$(find ..)/secret.xacro"/>'))
    one_error(run("info", robot), "$(find ..): not a package name")
    robot.write_text(robot_with("0", '<xacro:include filename="$(find private_pkg)/secret.xacro"/>'))
    res = run("info", robot)
    one_error(res, "no package 'private_pkg' found")
    assert "SECRET" not in res.stdout + res.stderr


# ---------------------------------------------------------------- xacro named .urdf or .xml


def test_a_urdf_with_xacro_elements_is_the_same_robot_as_named_xacro(tmp_path):
    """A .urdf (or .xml) with <xacro:...> elements is expanded as if named .xacro: same
    chain, --xacro-arg, --base/--tip, info's arguments, export --format urdf."""
    pkg = workspace(tmp_path)
    named = pkg / "urdf" / "arm.urdf.xacro"
    q = (0.3, -0.8)
    for suffix in (".urdf", ".xml"):
        robot = pkg / "urdf" / f"arm{suffix}"
        robot.write_text(ARM)
        for extra in ([], ["--xacro-arg", "L1:=1.25"], ["--base", "upper", "--tip", "tip"]):
            qs = ["-q", "0.7"] if "--base" in extra else ["-q", "0.3,-0.8"]
            a = run("jacobian", robot, *qs, "--json", *extra)
            b = run("jacobian", named, *qs, "--json", *extra)
            assert a.exit_code == 0 and b.exit_code == 0, a.stderr + b.stderr
            assert json.loads(a.stdout) == json.loads(b.stdout)
        assert np.allclose(tip_xy(run("fk", robot, "-q", "0.3,-0.8", "--json", "--xacro-arg", "L1:=1.25")),
                           planar(1.25, 0.3, *q))
        assert json.loads(run("info", robot, "--json").stdout)["xacro_args"] == {"L1": "0.5"}
        res = run("export", robot, "--format", "urdf")
        assert res.exit_code == 0 and res.stdout == run("export", named, "--format", "urdf").stdout


def test_xacro_in_a_comment_or_a_namespace_alone_is_not_expanded(monkeypatch):
    """xacro's output keeps xmlns:xacro, and published URDFs keep xacro elements in
    comments (11 of example-robot-data's): such a file is read as a URDF, not expanded."""
    from jaccli import xacrofile
    from jaccli.robotfile import is_xacro, load_text

    def refuse(*a, **k):
        raise AssertionError("expanded")

    monkeypatch.setattr(xacrofile, "expand", refuse)
    text = robot_with("0.5").replace("<link", '<!-- <xacro:stairs n="15"/> --><![CDATA[<xacro:x/>]]><link', 1)
    assert not is_xacro("t.urdf", text) and is_xacro("t.urdf", robot_with("0.5", '<xacro:property name="p"/>'))
    assert not is_xacro("t.yaml", "# <xacro:macro>\nconvention: chain\n")
    t0 = time.perf_counter()  # one pass, not a pass per comment
    assert not is_xacro("t.urdf", "<robot><xacro:" + "<!--" * 250_000)
    assert is_xacro("t.urdf", "<robot>" + "<!---->" * 100_000 + "<xacro:a/>")
    assert time.perf_counter() - t0 < 1
    assert load_text(text, "t.urdf", cache=False).variables == ["j"]


@FEW
@given(st.sampled_from(ESCAPES), st.sampled_from(range(len(PLACES))), st.sampled_from([".urdf", ".xml"]))
def test_escape_attempts_in_a_urdf_named_file_are_refused(tmp_path_factory, expr, place, suffix):
    """With <xacro:...> elements the file is expanded under the same rules as a .xacro;
    with a ${...} or $(eval ...) in an origin alone it is a URDF, whose unexpanded
    expression is refused unevaluated (jaccli.urdf)."""
    folder = tmp_path_factory.mktemp("evil")
    marker = folder / "MARKER"
    robot = folder / f"evil{suffix}"
    text = PLACES[place](expr.replace("MARKER", str(marker)))
    robot.write_text(text)
    t0 = time.perf_counter()
    commands = [["info", robot], ["fk", robot, "-q", "0"], ["export", robot, "--format", "urdf"]]
    for cmd in commands if "<xacro:" in text else commands[:2]:
        line = one_error(run(*cmd), str(robot))
        assert "<xacro:" in text or "an unexpanded" in line, line
    assert time.perf_counter() - t0 < 10  # three commands
    assert not marker.exists()


def test_a_urdf_named_file_reads_nothing_outside_and_no_environment(tmp_path, monkeypatch):
    pkg, secret = outside_files(tmp_path)
    monkeypatch.setenv("JACCLI_TEST_SECRET", "s3cr3t-value")
    robot = pkg / "evil.urdf"
    for attempt, says in ((f'<xacro:include filename="{secret}/secret.xacro"/>', "outside the packages"),
                          ('<xacro:include filename="link.xacro"/>', "outside the packages"),
                          ('<xacro:property name="p" value="1"/><link name="$(env JACCLI_TEST_SECRET)"/>',
                           "--xacro-env JACCLI_TEST_SECRET=VALUE")):
        robot.write_text(robot_with("0", attempt))
        res = run("info", robot, "--json")
        one_error(res, says)
        assert "SECRET_LINK_NAME" not in res.stdout + res.stderr and "s3cr3t" not in res.stdout + res.stderr


def test_the_cache_keys_a_urdf_with_xacro_elements_by_every_file_read(tmp_path, monkeypatch):
    """Its entry is a xacro entry: an edited YAML or included file is seen; unedited, a
    warm call does not expand again."""
    from jaccli import xacrofile
    from jaccli.robotfile import load

    pkg = workspace(tmp_path)
    robot = pkg / "urdf" / "arm.urdf"
    robot.write_text(ARM)
    assert np.allclose(tip_xy(run("fk", robot, "-q", "0,0", "--json")), [0.8, 0])
    (pkg / "config" / "arm.yaml").write_text("L2: 0.7\n")
    assert np.allclose(tip_xy(run("fk", robot, "-q", "0,0", "--json")), [1.2, 0])
    (pkg / "urdf" / "macros.xacro").write_text(MACROS.replace('<origin xyz="${x} 0 0"/>',
                                                              '<origin xyz="${2*x} 0 0"/>'))
    assert np.allclose(tip_xy(run("fk", robot, "-q", "0,0", "--json")), [1.7, 0])
    cold = load(str(robot))

    def refuse(*a, **k):
        raise AssertionError("expanded again")

    monkeypatch.setattr(xacrofile, "expand", refuse)
    warm = load(str(robot))
    assert warm.variables == cold.variables and warm.xacro_args == {"L1": "0.5"}
