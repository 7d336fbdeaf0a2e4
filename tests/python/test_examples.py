"""The examples of examples/python, on small cases: the sweep gives scripts/sweep.py's
sweep.json, the calibration finds a work-function difference."""
import os
import re
import subprocess
import sys

import pytest

import tribodem
from conftest import PAPC, ROOT

SWEEP_SETS = ['species.0.mass="1.5 g"', 'species.1.mass="1.5 g"', "container.size=[0.02,0.02,0.04]",
              "simulation.duration=0.01", "placement.settle=0.002"]


def python_env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.dirname(os.path.dirname(tribodem.__file__))  # this build's module
    env["MPLBACKEND"] = "Agg"
    return env


def sweep(script, out, extra=()):
    args = [sys.executable, script, PAPC, "--key", "container.vibration.0.frequency", "--values", "40,60",
            "--jobs", "2", "--out", out, *extra]
    for s in SWEEP_SETS:
        args += ["--set", s]
    subprocess.run(args, check=True, capture_output=True, env=python_env())
    return open(os.path.join(out, "sweep.json")).read().replace(out, "OUT")


def test_the_module_sweep_gives_the_scripts_sweep(exe, tmp_path):
    pytest.importorskip("matplotlib")
    mine = sweep(os.path.join(ROOT, "examples", "python", "sweep.py"), str(tmp_path / "module"))
    theirs = sweep(os.path.join(ROOT, "scripts", "sweep.py"), str(tmp_path / "cli"), ["--tribodem", exe])
    assert mine == theirs


def test_the_calibration_finds_a_difference():
    pytest.importorskip("scipy")
    script = os.path.join(ROOT, "examples", "python", "calibrate_work_function.py")
    r = subprocess.run([sys.executable, script, "--duration", "0.004", "--target", "0.1", "--threads", "2"],
                       check=True, capture_output=True, text=True, env=python_env())
    m = re.search(r"work function: ([0-9.]+) eV", r.stdout)
    assert m and 0.05 < float(m.group(1)) < 1.5, r.stdout
