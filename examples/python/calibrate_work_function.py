#!/usr/bin/python3
"""Calibrates the PA-PC work-function difference: finds the difference (PC's work function
minus PA's, eV) for which a short PA/PC bed's PA charge-to-mass ratio at the end of the run
matches a target (nC/g), by scipy.optimize.brentq on runs made with the Python module.

  PYTHONPATH=build/python examples/python/calibrate_work_function.py --target 0.25

The bed is the paper's case (examples/pa_pc_vibrated_bed/scenario.toml) made small: about
190 grains in a 20 x 20 mm box, settled, then shaken for --duration s per try. Settling
exchanges no charge and the seed is the scenario's, so every try shakes the same settled bed:
only the work function changes.
"""
import argparse
import os
import shutil
import tempfile

from scipy.optimize import brentq

import tribodem

here = os.path.dirname(os.path.abspath(__file__))
SCENARIO = os.path.join(here, "..", "pa_pc_vibrated_bed", "scenario.toml")
PA_WORK_FUNCTION = 4.3  # eV, as in the scenario
SMALL = {"species.0.mass": "1.5 g", "species.1.mass": "1.5 g", "container.size": [0.02, 0.02, 0.04],
         "placement.settle": 0.01, "output.series_every": 0.001, "output.snapshot_every": 0.0,
         "output.particles_csv_every": 0.0}


def q_over_m(run, species):
    """The species' total charge over its total mass (nC/g), from the module's arrays."""
    mine = run.species == species
    return run.charges[mine].sum() / run.masses[mine].sum() * 1e6  # C/kg -> nC/g


def pa_charge(delta, args, work):
    """PA's q/m after args.duration s of shaking with PC's work function PA's + delta (eV)."""
    sets = dict(SMALL, **{"simulation.duration": args.duration, "material.1.work_function": f"{PA_WORK_FUNCTION + delta!r} eV"})
    out = os.path.join(work, f"try_{delta:.6f}")
    run = tribodem.Run(tribodem.load_scenario(SCENARIO, sets), out, overwrite=True, threads=args.threads)
    run.finish()
    q = q_over_m(run, 0)
    print(f"  delta = {delta:.4f} eV: PA q/m = {q:+.4f} nC/g", flush=True)
    return q


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--target", type=float, default=0.25, help="PA's q/m to match (nC/g)")
    p.add_argument("--duration", type=float, default=0.01, help="shaking time of each try (s, simulated)")
    p.add_argument("--bracket", type=float, nargs=2, default=[0.05, 1.5], help="delta range searched (eV)")
    p.add_argument("--threads", type=int, default=0)
    args = p.parse_args()
    work = tempfile.mkdtemp(prefix="calibrate_")
    try:
        delta = brentq(lambda d: pa_charge(d, args, work) - args.target, *args.bracket, xtol=1e-3)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"PC - PA work function: {delta:.4f} eV (PC at {PA_WORK_FUNCTION + delta:.4f} eV) "
          f"gives PA q/m = {args.target} nC/g after {args.duration} s")


if __name__ == "__main__":
    main()
