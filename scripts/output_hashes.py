#!/usr/bin/env python3
"""Hashes every output file of a set of short runs, for refactors that must keep the bits.

    scripts/output_hashes.py build/tribodem > after.txt
    diff before.txt after.txt

The runs are the bundled examples, shortened, and the variants the test suite runs
(linear law, the direct and mesh fields, electrodes, a checkpoint, one and two
threads). run.json is hashed without its wall-clock figures and host.
"""
import hashlib
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
BED = os.path.join(ROOT, "examples", "vibrated_bed", "scenario.toml")
PAPC = os.path.join(ROOT, "examples", "pa_pc_vibrated_bed", "scenario.toml")
LID = os.path.join(ROOT, "examples", "pa_pc_vibrated_bed", "with_electrodes.toml")
FULL = os.path.join(ROOT, "examples", "pa_pc_vibrated_bed", "full.toml")

SMALL = ['species.0.mass="1.5 g"', 'species.1.mass="1.5 g"', "container.size=[0.02, 0.02, 0.04]",
         "simulation.duration=0.004", "placement.settle=0.002", "charging.speedup=100.0",
         "output.series_every=0.0002", "output.snapshot_every=0.002", "output.particles_csv_every=0.002"]
BED_SHORT = ["simulation.duration=0.004", "placement.settle=0.002", "species.0.count=400",
             "output.snapshot_every=0.002", "output.particles_csv_every=0.002", "output.series_every=0.0005",
             "species.0.initial_charge=1e-12"]

CASES = {
    "bed": (BED, BED_SHORT, 2, []),
    "bed_linear": (BED, BED_SHORT + ['contact.model="linear"', 'contact.stiffness="5000 N/m"'], 1, []),
    "bed_example": (BED, ["simulation.duration=0.003", "placement.settle=0.003"], 2, []),
    "papc_none": (PAPC, SMALL, 2, []),
    "papc_direct": (PAPC, SMALL + ['field.solver="direct"', "field.update_interval=10"], 2, []),
    "papc_mesh": (PAPC, SMALL + ['field.solver="mesh"', "field.update_interval=10"], 2, ["--checkpoint-at-step", "4000"]),
    "papc_mesh_1thread": (PAPC, SMALL + ['field.solver="mesh"', "field.update_interval=10"], 1, []),
    "papc_periodic": (PAPC, SMALL + ["container.size=[0.03, 0.03, 0.08]", 'container.periodic=["x", "y"]',
                                     'field.solver="mesh"', "field.update_interval=10",
                                     "field.short_range_interval=3"], 2, []),
    "papc_example": (PAPC, ["simulation.duration=0.002", "placement.settle=0.004"], 2, []),
    "lid": (LID, ['species.0.mass="1 g"', 'species.1.mass="3 g"', "container.size=[0.025, 0.025, 0.05]",
                  "simulation.duration=0.002", "placement.settle=0.001", 'field.solver="mesh"',
                  "field.update_interval=20", 'species.1.initial_charge="-20 pC"',
                  "output.snapshot_every=0.001", "output.series_every=0.001"], 2, []),
    "lid_example": (LID, ["simulation.duration=0.002", "placement.settle=0.002"], 2, []),
    "full": (FULL, ['species.0.mass="2 g"', 'species.1.mass="2 g"', "simulation.duration=0.001",
                    "placement.settle=0.001", "output.series_every=0.0002"], 2, []),
}

TIMING = {"wall_time_s", "settle_wall_time_s", "ns_per_particle_step", "time_split_s", "machine", "threads",
          "scenario_file"}


def digest(path, out):
    if os.path.basename(path) == "run.json":
        meta = json.loads(open(path).read().replace(out, "OUT"))
        for k in TIMING:
            meta.pop(k, None)
        return hashlib.sha256(json.dumps(meta, sort_keys=True).encode()).hexdigest()
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def main():
    exe = os.path.abspath(sys.argv[1])
    only = sys.argv[2:]
    with tempfile.TemporaryDirectory() as tmp:
        for name, (scenario, sets, threads, extra) in CASES.items():
            if only and name not in only:
                continue
            out = os.path.join(tmp, name)
            args = [exe, "run", scenario, "--out", out, "--quiet", "--threads", str(threads)] + extra
            for s in sets:
                args += ["--set", s]
            subprocess.run(args, check=True)
            for root, _, names in sorted(os.walk(out)):
                for n in sorted(names):
                    if n == ".lock":
                        continue
                    p = os.path.join(root, n)
                    print(f"{digest(p, out)}  {name}/{os.path.relpath(p, out)}", flush=True)


if __name__ == "__main__":
    main()
