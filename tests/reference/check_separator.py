#!/usr/bin/python3
"""A small free-fall separator, from the command line to the plots: two species feeders
(PA at +5 nC/g, PC at -8 nC/g) between plates at +-10 kV, a collection plane with two bins.
- run.json's "flow": fed = collected + in the domain + lost.
- departures.csv has a row per grain that left; bins.csv's counts, masses, purities and
  recoveries are those worked out here from departures.csv and the masses fed.
- PA lands on the -10 kV side, PC on the +10 kV side, each about as far as one grain alone would.
- `tribodem plot` writes landing.png, separation.png and summary.json's "separation".
- A run stopped with a checkpoint and resumed writes the same departures, bins and splitter."""
import csv
import filecmp
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import Checks  # noqa: E402

exe, plot = sys.argv[1], sys.argv[2]
check = Checks()
SCENARIO = os.path.join(os.path.dirname(os.path.abspath(__file__)), "small_separator.toml")


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def run(args):
    r = subprocess.run([exe] + args + ["--quiet"], capture_output=True, text=True)
    if r.returncode:
        print(r.stderr[-2000:])
    return r.returncode


with tempfile.TemporaryDirectory() as tmp:
    scenario = SCENARIO
    out = os.path.join(tmp, "sep")
    check(run(["run", scenario, "--out", out]) == 0, "the separator runs")
    flow = json.load(open(os.path.join(out, "run.json")))["flow"]
    check(flow["fed"] == 240 and flow["fed"] == flow["collected"] + flow["in_domain"] + flow["lost"]
          and flow["collected"] > 150,
          f"fed {flow['fed']} = collected {flow['collected']} + in the domain {flow['in_domain']} + lost {flow['lost']}")
    left = rows(os.path.join(out, "departures.csv"))
    check(len(left) == flow["collected"] + flow["lost"], f"departures.csv: {len(left)} rows, one per grain that left")
    fed = {s["species"]: s["mass_kg"] for s in flow["fed_species"]}
    bins = rows(os.path.join(out, "bins.csv"))
    worst = 0.0
    for b in bins:
        if not b["bin"]:
            continue
        here = [d for d in left if d["bin"] == b["bin"]]
        mass = {s: sum(float(d["mass_kg"]) for d in here if d["species"] == s) for s in fed}
        mine = mass[b["species"]]
        total = sum(mass.values())
        count = sum(1 for d in here if d["species"] == b["species"])
        purity = mine / total if total else None
        recovery = mine / fed[b["species"]]
        ok = int(b["count"]) == count and abs(float(b["mass_kg"]) - mine) <= 1e-8 * (mine + 1e-12)
        ok = ok and (purity is None and b["purity"] == "" or abs(float(b["purity"]) - purity) < 1e-6)
        ok = ok and abs(float(b["recovery"]) - recovery) < 1e-6
        worst = max(worst, 0 if ok else 1)
    check(worst == 0, "bins.csv: counts, masses, purity and recovery as worked out from departures.csv")
    pa = [float(d["x"]) for d in left if d["species"] == "PA" and d["outlet"] == "collector"]
    pc = [float(d["x"]) for d in left if d["species"] == "PC" and d["outlet"] == "collector"]
    # One grain alone lands 0.0165 m off (PA) for the mean 0.375 m of fall at 0.2 m/s; in the crowd
    # leaving the slot, collisions between grains drifting apart take some of that off.
    mean_pa, mean_pc = sum(pa) / len(pa), sum(pc) / len(pc)
    check(0.010 < mean_pa < 0.02 and -0.03 < mean_pc < -0.016,
          f"PA lands towards the -10 kV plate (mean x {mean_pa:.4f} m; one grain alone 0.0165), "
          f"PC towards +10 kV ({mean_pc:.4f} m; one alone -0.026)")
    r = subprocess.run(["/usr/bin/python3", plot, out], capture_output=True, text=True)
    summary = json.load(open(os.path.join(out, "summary.json"))) if r.returncode == 0 else {}
    sep = summary.get("separation", {})
    curve = sep.get("splitter", {}).get("species", {})
    check(r.returncode == 0 and all(os.path.exists(os.path.join(out, f)) for f in ("landing.png", "separation.png"))
          and set(curve) == {"PA", "PC"} and curve["PA"]["product"] == "above" and len(curve["PA"]["purity"]) == 101,
          f"plot: landing.png, separation.png, summary.json's separation ({r.stderr.strip()[-300:]})")
    check("separation: fed 240" in r.stdout, "plot prints the separation")
    again = os.path.join(tmp, "again")
    check(run(["run", scenario, "--out", again, "--checkpoint-at-step", "40000"]) == 0 and
          run(["resume", again]) == 0, "stopped at step 40000 with a checkpoint, and resumed")
    same = all(filecmp.cmp(os.path.join(out, f), os.path.join(again, f), shallow=False)
               for f in ("departures.csv", "bins.csv", "splitter.csv", "series.csv"))
    check(same, "the resumed run's departures.csv, bins.csv, splitter.csv and series.csv are the straight run's")
check.finish()
