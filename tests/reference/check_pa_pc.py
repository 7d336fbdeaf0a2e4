#!/usr/bin/python3
"""The paper's case, shortened: a small PA/PC bed with charging sped up. PA
(4.3 eV) must end positive and PC (4.8 eV) negative, the charge of particles,
walls and ground must stay zero to round-off, and both species must level off
(the fitted tau shorter than a third of the simulated time)."""
import csv
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import Checks  # noqa: E402

exe, scenario, plot = sys.argv[1], sys.argv[2], sys.argv[3]
check = Checks()


duration = 0.3
with tempfile.TemporaryDirectory() as out:
    subprocess.run([exe, "run", scenario, "--out", out, "--quiet",
                    "--set", 'species.0.mass="4 g"', "--set", 'species.1.mass="4 g"',
                    "--set", "container.size=[0.025, 0.025, 0.05]", "--set", f"simulation.duration={duration}",
                    "--set", "placement.settle=0.05", "--set", "charging.speedup=150.0",
                    "--set", "output.series_every=0.005", "--set", "output.snapshot_every=0.1",
                    "--set", "output.particles_csv_every=0.1"], check=True)
    subprocess.run(["/usr/bin/python3", plot, out], check=True, capture_output=True)
    summary = json.load(open(os.path.join(out, "summary.json")))
    pa, pc = summary["species"]["PA"], summary["species"]["PC"]
    check(pa["final_charge_to_mass_nC_per_g"] > 0, f"PA ends positive ({pa['final_charge_to_mass_nC_per_g']:.3g} nC/g)")
    check(pc["final_charge_to_mass_nC_per_g"] < 0, f"PC ends negative ({pc['final_charge_to_mass_nC_per_g']:.3g} nC/g)")
    for name, s in [("PA", pa), ("PC", pc)]:
        check(2 * 0.005 < s["tau_s"] < duration / 3,
              f"{name} levels off: tau = {s['tau_s']:.3g} s, resolved (> 2 samples) and < {duration / 3:.3g} s")
    with open(os.path.join(out, "series.csv")) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    last = rows[-1]
    walls = sum(float(v) for k, v in last.items() if k.startswith("charge_") and k.endswith("_C") and k != "charge_to_ground_C")
    total = float(last["particle_charge_C"]) + walls + float(last["charge_to_ground_C"])
    scale = abs(float(last["particle_charge_C"])) + abs(walls) + 1e-30
    check(abs(total) <= 1e-12 * scale, f"charge conserved: particles + walls + ground = {total:.3g} C (scale {scale:.3g} C)")
    check(len(summary["collisions"]) > 0 and summary["collisions"][0]["per_particle_per_s"] > 0, "collision rates reported")
check.finish()
