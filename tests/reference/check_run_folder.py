#!/usr/bin/python3
"""The messages of run and resume:
- command-line errors exit 2, --help 0; a run of no particles ends with a sane line."""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import Checks  # noqa: E402

exe, scenario = sys.argv[1], sys.argv[2]
check = Checks()

small = ["--set", 'species.0.mass="1.5 g"', "--set", 'species.1.mass="1.5 g"',
         "--set", "container.size=[0.02, 0.02, 0.04]", "--set", "simulation.duration=0.002",
         "--set", "output.series_every=0.0002", "--set", "output.snapshot_every=0.001",
         "--set", "output.particles_csv_every=0.001"]


def run(args, **kw):
    return subprocess.run([exe] + args, capture_output=True, text=True, **kw)


with tempfile.TemporaryDirectory() as tmp:
    # the command line
    for args, code in ((["run", scenario, "--out", os.path.join(tmp, "x"), "--no-such-flag"], 2), (["run"], 2),
                       ([], 2), (["resume", tmp, "--checkpoint-at-step", "-5"], 2),
                       (["run", scenario, "--out", os.path.join(tmp, "x"), "--checkpoint-at-step", "-1"], 2),
                       (["--help"], 0), (["run", "--help"], 0), (["--version"], 0)):
        r = run(args)
        check(r.returncode == code, f"tribodem {' '.join(args[-2:])}: exit {r.returncode} (wants {code})")
    none = os.path.join(tmp, "none")
    r = run(["run", scenario, "--out", none] + small + ["--set", 'species.0.mass="0 g"', "--set", 'species.1.mass="0 g"'])
    done = [l for l in r.stderr.splitlines() if l.startswith("done")]
    check(r.returncode == 0 and done and "inf" not in done[0] and "no particles" in done[0], f"no particles: {done}")

check.finish()
