#!/usr/bin/python3
"""scripts/sweep.py on the Python module: the same sweep (a scenario run for several values of
one key, q_sat and tau fitted per species, OUT/sweep.json and OUT/sweep.png), with each run made
by tribodem.Run in a thread of this process instead of a `tribodem run` process. The runs step
with the GIL released, so --jobs of them go on at once, one OpenMP thread each.

  PYTHONPATH=build/python examples/python/sweep.py examples/pa_pc_vibrated_bed/scenario.toml \\
      --key container.vibration.0.frequency --values 40,50,60 \\
      --set simulation.duration=0.4 --jobs 2 --out runs/sweep_frequency

The options are scripts/sweep.py's (--gamma G holds Gamma while the frequency changes).
"""
import math
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "scripts"))
import sweep  # noqa: E402  (scripts/sweep.py: its options, analysis and plots)

import tribodem  # noqa: E402


def run_one(args, index, value):
    """One run of the sweep, by the module: the same overrides as scripts/sweep.py passes to --set."""
    out = os.path.join(args.out, str(index))
    sets = [f"{args.key}={value}"] + args.set
    if args.gamma is not None:
        f = sweep.hertz(value)
        amp = args.gamma * sweep.gravity(args) / (2 * math.pi * f) ** 2
        sets.append(f"container.vibration.{sweep.frequency_term(args.key)}.amplitude={amp!r}")
    try:
        run = tribodem.Run(tribodem.load_scenario(args.scenario, sets), out, overwrite=True, threads=1)
        run.settle()
        code = run.finish()
    except tribodem.Error as e:
        raise RuntimeError(f"run {index} ({args.key}={value}) failed: {e}") from None
    if code != 0:
        raise RuntimeError(f"run {index} ({args.key}={value}) stopped with exit code {code}")
    return out


if __name__ == "__main__":
    sweep.run_one = run_one  # everything else is scripts/sweep.py's
    sweep.main()
