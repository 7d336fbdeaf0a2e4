#!/usr/bin/python3
"""A small sensitivity sweep: runs a scenario for several values of one key, in
parallel processes (one thread each), fits q(t) = q_sat (1 - exp(-t/tau)) to each
species of each run, and plots q_sat and tau against the value.

  scripts/sweep.py examples/pa_pc_vibrated_bed/scenario.toml \\
      --key container.vibration.0.frequency --values 40,50,60 \\
      --set simulation.duration=0.4 --jobs 2 --out runs/sweep_frequency

Values are TOML, as with --set ("0.3 mm" needs its quotes: --values '"0.2 mm","0.3 mm"').
Writes OUT/sweep.json and OUT/sweep.png; each run is OUT/<index>/.
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_run  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))


def split_values(text):
    out, depth, cur, quoted = [], 0, "", False
    for ch in text:
        if ch == '"':
            quoted = not quoted
        if ch in "[{" and not quoted:
            depth += 1
        if ch in "]}" and not quoted:
            depth -= 1
        if ch == "," and depth == 0 and not quoted:
            out.append(cur.strip())
            cur = ""
        else:
            cur += ch
    if cur.strip():
        out.append(cur.strip())
    return out


def run_one(args, index, value):
    out = os.path.join(args.out, str(index))
    # --overwrite: a sweep run again replaces its own runs
    cmd = [args.tribodem, "run", args.scenario, "--out", out, "--quiet", "--overwrite", "--threads", "1",
           "--set", f"{args.key}={value}"] + sum((["--set", s] for s in args.set), [])
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"run {index} ({args.key}={value}) failed:\n{r.stderr}")
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenario")
    p.add_argument("--key", required=True)
    p.add_argument("--values", required=True)
    p.add_argument("--set", action="append", default=[])
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    p.add_argument("--out", default="runs/sweep")
    p.add_argument("--tribodem", default=os.path.join(here, "..", "build", "tribodem"))
    args = p.parse_args()
    values = split_values(args.values)
    os.makedirs(args.out, exist_ok=True)
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        runs = list(pool.map(lambda iv: run_one(args, *iv), enumerate(values)))
    results = []
    for value, run in zip(values, runs):
        species = {}
        for name, rows in group_species(run).items():
            fit = plot_run.fit_saturation([r[0] for r in rows], [r[1] for r in rows])
            species[name] = {"q_sat_nC_per_g": fit["q_sat"], "q_sat_uncertainty_nC_per_g": fit["q_sat_err"],
                             "tau_s": fit["tau"], "tau_uncertainty_s": fit["tau_err"]}
        results.append({"value": value, "run": run, "species": species})
    with open(os.path.join(args.out, "sweep.json"), "w") as f:
        json.dump({"scenario": args.scenario, "key": args.key, "set": args.set, "results": results}, f, indent=2)

    labels = [str(v).strip('"') for v in values]
    xs = list(range(len(values)))
    try:
        xs = [float(v) for v in values]
    except ValueError:
        pass
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for name in results[0]["species"]:
        qs = [r["species"][name]["q_sat_nC_per_g"] for r in results]
        qe = [r["species"][name]["q_sat_uncertainty_nC_per_g"] for r in results]
        ts = [r["species"][name]["tau_s"] for r in results]
        te = [r["species"][name]["tau_uncertainty_s"] for r in results]
        a.errorbar(xs, qs, yerr=qe, marker="o", capsize=3, label=name)
        b.errorbar(xs, ts, yerr=te, marker="o", capsize=3, label=name)
    for ax, what in [(a, "q_sat (nC/g)"), (b, "tau (s, simulated)")]:
        ax.set_xticks(xs)
        ax.set_xticklabels(labels)
        ax.set_xlabel(args.key)
        ax.set_ylabel(what)
        ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "sweep.png"), dpi=110)
    for r in results:
        print(r["value"], {n: (round(s["q_sat_nC_per_g"], 4), round(s["tau_s"], 4)) for n, s in r["species"].items()})
    print(f"wrote {args.out}/sweep.json and {args.out}/sweep.png")


def group_species(run):
    rows = plot_run.read_csv(os.path.join(run, "species.csv"))
    out = {}
    for r in rows:
        out.setdefault(r["species"], []).append((float(r["time_s"]), float(r["charge_to_mass_nC_per_g"])))
    return out


if __name__ == "__main__":
    main()
