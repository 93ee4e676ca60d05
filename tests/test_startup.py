"""Start-up cost: what the JSON path of a DH robot must not import (measured by
benchmarks/run.py; here only which modules load, which does not depend on the machine)."""

import json
import subprocess
import sys

import pytest

HEAVY = ("rich", "jsonschema", "fastjsonschema", "yourdfpy", "trimesh", "sympy", "matplotlib", "scipy",
         "jaccli._robot_schema", "jaccli.batch")

PROBE = """
import json, sys
sys.argv = ["jaccli", *json.loads(sys.argv[1])]
from jaccli.cli import main
try:
    main()
except SystemExit as exc:
    assert not exc.code, exc.code
print(json.dumps(sorted(sys.modules)), file=sys.stderr)
"""


def modules_loaded(*args) -> set[str]:
    out = subprocess.run([sys.executable, "-c", PROBE, json.dumps(args)], capture_output=True, text=True, check=True)
    return set(json.loads(out.stderr.strip().splitlines()[-1]))


@pytest.mark.parametrize("args", [
    ("jacobian", "planar-2r", "-q", "30,45", "--deg", "--json"),
    ("fk", "puma560", "-q", "0,0,0,0,0,0", "--format", "csv"),
])
def test_json_path_skips_heavy_modules(args):
    loaded = modules_loaded(*args)
    assert "jaccli.kinematics" in loaded  # the probe did run the command
    heavy = sorted(m for m in loaded if m.split(".")[0] in HEAVY or m in HEAVY)
    assert not heavy, heavy


def test_table_path_loads_rich_and_a_file_is_validated(tmp_path):
    """The other side: the table writer imports rich, and a robot file that is not a
    built-in's own text goes through the schema validator."""
    assert "rich" in modules_loaded("jacobian", "planar-2r", "-q", "30,45", "--deg")
    f = tmp_path / "arm.yaml"
    f.write_text("joints:\n  - {a: 1}\n")
    assert "jaccli._robot_schema" in modules_loaded("jacobian", str(f), "-q", "0", "--json")


BLAS = """
import json, sys
from jaccli import cli  # sets the BLAS threads before numpy is imported
import threadpoolctl
print(json.dumps({i["internal_api"]: i["num_threads"] for i in threadpoolctl.threadpool_info()}))
"""


def test_the_command_runs_blas_on_one_thread_unless_told_otherwise():
    """jaccli/cli.py: a second BLAS thread only spins on jaccli's small matrices."""
    pytest.importorskip("threadpoolctl")
    import os

    blas = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS")
    env = {k: v for k, v in os.environ.items() if k not in blas}

    def run(**extra):
        return json.loads(subprocess.run([sys.executable, "-c", BLAS], env={**env, **extra},
                                         capture_output=True, text=True, check=True).stdout)

    default = run()
    assert default and set(default.values()) == {1}, default
    if os.cpu_count() and os.cpu_count() > 1:
        assert set(run(OPENBLAS_NUM_THREADS="2", MKL_NUM_THREADS="2").values()) == {2}
