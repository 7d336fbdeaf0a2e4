"""The module's tests: tribodem from build/python (or TRIBODEM_PYTHONPATH), the command line
from build/tribodem (or TRIBODEM_EXE); ctest sets both for its build."""
import os
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.path.join(ROOT, "build")
sys.path.insert(0, os.environ.get("TRIBODEM_PYTHONPATH", os.path.join(BUILD, "python")))

PAPC = os.path.join(ROOT, "examples", "pa_pc_vibrated_bed", "scenario.toml")
BED = os.path.join(ROOT, "examples", "vibrated_bed", "scenario.toml")
BAD = os.path.join(ROOT, "tests", "reference", "bad_scenarios")
# a bed of some 190 grains, charging on, a few thousand steps: a second or so a run
SMALL = {"species.0.mass": "1.5 g", "species.1.mass": "1.5 g", "container.size": [0.02, 0.02, 0.04],
         "simulation.duration": 0.002, "placement.settle": 0.001, "output.series_every": 0.0002,
         "output.snapshot_every": 0.001, "output.particles_csv_every": 0.001}
# a handful of grains and steps, for the create/destroy cycles
TINY = {"species.0.count": 8, "container.size": [0.012, 0.012, 0.03], "simulation.steps": 3,
        "placement.settle": 0.0, "output.series_every": 0.0, "output.snapshot_every": 0.0,
        "output.particles_csv_every": 0.0}


@pytest.fixture(scope="session")
def exe():
    path = os.environ.get("TRIBODEM_EXE", os.path.join(BUILD, "tribodem"))
    if not os.path.exists(path):
        pytest.skip(f"no command line at {path}")
    return path
