#!/usr/bin/python3
"""A small sensitivity sweep: runs a scenario for several values of one key, in
parallel processes (one thread each), fits q(t) = q_sat (1 - exp(-t/tau)) to each
species of each run, and plots q_sat and tau against the value.

  scripts/sweep.py examples/pa_pc_vibrated_bed/scenario.toml \\
      --key container.vibration.0.frequency --values 40,50,60 \\
      --set simulation.duration=0.4 --jobs 2 --out runs/sweep_frequency

Values are TOML, as with --set ("0.3 mm" needs its quotes: --values '"0.2 mm","0.3 mm"').
The plot's value axis is in SI (the resolved value from each run's run.json), its unit named.

A sweep of a vibration's frequency holds its amplitude, so Gamma = A (2 pi f)^2 / g changes
with f (the output and plot say so and give Gamma per run). With --gamma G it holds Gamma
instead: each run's amplitude is set to A = G g / (2 pi f)^2 (f in Hz: plain numbers or
"50 Hz"; g from the scenario's simulation.gravity, 9.81 m/s^2 by default).

Writes OUT/sweep.json and OUT/sweep.png; each run is OUT/<index>/.
"""
import argparse
import concurrent.futures
import json
import math
import os
import re
import subprocess
import sys
import tomllib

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


# the SI unit of each dimension of `tribodem schema`
SI = {"time": "s", "length": "m", "velocity": "m/s", "pressure": "Pa", "energy": "J", "charge": "C", "voltage": "V",
      "stiffness": "N/m", "mass": "kg", "frequency": "Hz", "electric field": "V/m", "density": "kg/m^3", "angle": "rad",
      "acceleration": "m/s^2"}


def schema_key(key):
    """container.vibration.0.frequency or material[0].density -> container.vibration[].frequency"""
    return re.sub(r"\.\d+(?=\.|$)", "[]", re.sub(r"\[(\d+)\]", r".\1", key))


def unit_of(tribodem, key):
    """The key's SI unit, from `tribodem schema`; "" for a plain number, None when unknown."""
    try:
        text = subprocess.run([tribodem, "schema"], capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    for line in text.splitlines():
        cells = [c.strip() for c in line.split("|")]
        if len(cells) > 4 and cells[1] == f"`{schema_key(key)}`":
            dim = cells[3].split(" (")[0].strip()
            return SI.get(dim, "") if dim else ""
    return None


def resolved(run, key):
    """The key's resolved (SI) value in the run's run.json, or None."""
    try:
        node = json.load(open(os.path.join(run, "run.json")))["resolved_scenario"]
        for part in re.sub(r"\[(\d+)\]", r".\1", key).split("."):
            node = node[int(part)] if isinstance(node, list) else node[part]
        return float(node)
    except (OSError, ValueError, KeyError, IndexError, TypeError):
        return None


def frequency_term(key):
    """The vibration term's index when key is a vibration's frequency, else None."""
    m = re.fullmatch(r"container\.vibration(?:\.|\[)(\d+)\]?\.frequency", key)
    return int(m.group(1)) if m else None


def hertz(value):
    m = re.fullmatch(r'"?\s*([-+0-9.eE]+)\s*(k?Hz)?\s*"?', value.strip())
    if not m:
        raise ValueError(f"--gamma needs frequencies in Hz (plain numbers or \"50 Hz\"), got {value}")
    return float(m.group(1)) * (1e3 if m.group(2) == "kHz" else 1.0)


def gravity(args):
    """simulation.gravity (m/s^2) from --set or the scenario file; 9.81 when not given."""
    text = next((s.split("=", 1)[1] for s in args.set if s.split("=", 1)[0].strip() == "simulation.gravity"), None)
    if text is None:
        try:
            text = tomllib.load(open(args.scenario, "rb")).get("simulation", {}).get("gravity")
        except (OSError, tomllib.TOMLDecodeError):
            text = None
    if text is None:
        return 9.81
    m = re.fullmatch(r'"?\s*([-+0-9.eE]+)\s*(m/s\^2)?\s*"?', str(text).strip())
    if not m:
        sys.exit(f"--gamma: cannot read simulation.gravity = {text}; give it in m/s^2")
    return float(m.group(1))


def run_one(args, index, value):
    out = os.path.join(args.out, str(index))
    extra = []
    if args.gamma is not None:
        f = hertz(value)
        amp = args.gamma * gravity(args) / (2 * math.pi * f) ** 2
        extra = ["--set", f"container.vibration.{frequency_term(args.key)}.amplitude={amp!r}"]
    # --overwrite: a sweep run again replaces its own runs
    cmd = [args.tribodem, "run", args.scenario, "--out", out, "--quiet", "--overwrite", "--threads", "1",
           "--set", f"{args.key}={value}"] + sum((["--set", s] for s in args.set), []) + extra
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
    p.add_argument("--gamma", type=float, help="with --key container.vibration.N.frequency: hold Gamma at this "
                   "value, setting each run's amplitude to Gamma g / (2 pi f)^2")
    args = p.parse_args()
    values = split_values(args.values)
    if args.gamma is not None and frequency_term(args.key) is None:
        p.error("--gamma goes with --key container.vibration.N.frequency")
    for v in values if args.gamma is not None else []:
        try:
            hertz(v)
        except ValueError as e:
            p.error(str(e))
    os.makedirs(args.out, exist_ok=True)
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        runs = list(pool.map(lambda iv: run_one(args, *iv), enumerate(values)))
    results = []
    for value, run in zip(values, runs):
        species = {}
        for name, rows in group_species(run).items():
            a = plot_run.analyse([r[0] for r in rows], [r[1] for r in rows])
            fit = a.pop("single", None) or {}
            sat = a["status"] == "saturated"
            species[name] = {"status": a["status"], "peak": a["peak"], "last": a["last"],
                             "q_sat_nC_per_g": plot_run.finite(fit.get("q_sat")) if sat else None,
                             "q_sat_uncertainty_nC_per_g": plot_run.finite(fit.get("q_sat_err")) if sat else None,
                             "tau_s": plot_run.finite(fit.get("tau")), "tau_uncertainty_s": plot_run.finite(fit.get("tau_err")),
                             "fit_rms_nC_per_g": plot_run.finite(fit.get("rms"))}
        meta = json.load(open(os.path.join(run, "run.json")))
        results.append({"value": value, "value_si": resolved(run, args.key), "gamma": plot_run.finite(meta.get("gamma")),
                        "run": run, "species": species})
    unit = unit_of(args.tribodem, args.key)
    held = None
    if frequency_term(args.key) is not None:
        gammas = [r["gamma"] for r in results if r["gamma"] is not None]
        amp = resolved(runs[0], f"container.vibration.{frequency_term(args.key)}.amplitude")
        if args.gamma is not None:
            held = f"Gamma held at {args.gamma:g}: the amplitude set to Gamma g / (2 pi f)^2 in each run"
        elif gammas:
            held = (f"the amplitude is held ({amp * 1e3:.3g} mm), so Gamma = A (2 pi f)^2 / g changes: "
                    f"{min(gammas):.3g} to {max(gammas):.3g} (--gamma G holds Gamma instead)")
    with open(os.path.join(args.out, "sweep.json"), "w") as f:
        json.dump({"scenario": args.scenario, "key": args.key, "unit": unit, "set": args.set, "gamma_held": args.gamma,
                   "note": held, "results": results}, f, indent=2, allow_nan=False)

    xs = [r["value_si"] for r in results]
    numeric = all(x is not None for x in xs)
    if not numeric:
        xs = list(range(len(values)))
    labels = [str(v).strip('"') for v in values]
    if frequency_term(args.key) is not None:
        labels = [f"{lab}\nGamma {r['gamma']:.2g}" if r["gamma"] is not None else lab for lab, r in zip(labels, results)]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10.5, 4.4))
    for i, name in enumerate(results[0]["species"]):
        sp = [r["species"].get(name, {}) for r in results]
        sat = [s.get("q_sat_nC_per_g") is not None for s in sp]
        q = [s["q_sat_nC_per_g"] if ok else (s.get("last") or {}).get("value_nC_per_g") for s, ok in zip(sp, sat)]
        qe = [s.get("q_sat_uncertainty_nC_per_g") or 0 for s in sp]
        color = f"C{i}"
        a.plot(xs, [v if v is not None else float("nan") for v in q], "-", color=color, lw=0.8)
        a.errorbar([x for x, ok in zip(xs, sat) if ok], [v for v, ok in zip(q, sat) if ok],
                   yerr=[e for e, ok in zip(qe, sat) if ok], fmt="o", capsize=3, color=color, label=f"{name}: q_sat" if any(sat) else None)
        a.plot([x for x, ok in zip(xs, sat) if not ok], [v for v, ok in zip(q, sat) if not ok], "o", mfc="none",
               color=color, label=f"{name}: last value (not saturated)" if not all(sat) else None)
        ts = [s.get("tau_s") if s.get("tau_s") is not None else float("nan") for s in sp]
        te = [s.get("tau_uncertainty_s") or 0 for s in sp]
        b.errorbar(xs, ts, yerr=te, marker="o", capsize=3, label=name, color=color)
    xlabel = args.key + (f" ({unit})" if unit else "") + ("" if numeric else " (value as given)")
    for ax, what in [(a, "q_sat or the last q/m (nC/g)"), (b, "tau (s, simulated)")]:
        ax.set_xticks(xs)
        ax.set_xticklabels(labels, fontsize=8)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(what)
        ax.legend(fontsize=8)
    if held:
        fig.suptitle(held, fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "sweep.png"), dpi=110)

    def short(x):
        return None if x is None else round(x, 4)

    for r in results:
        print(r["value"] + (f" (Gamma {r['gamma']:.3g})" if held and r["gamma"] is not None else ""),
              {n: (s["status"], short(s["q_sat_nC_per_g"]), short(s["tau_s"])) for n, s in r["species"].items()})
    if held:
        print(held)
    print(f"wrote {args.out}/sweep.json and {args.out}/sweep.png")


def group_species(run):
    rows = plot_run.read_csv(os.path.join(run, "species.csv"))
    out = {}
    for r in rows:
        out.setdefault(r["species"], []).append((float(r["time_s"]), float(r["charge_to_mass_nC_per_g"])))
    return out


if __name__ == "__main__":
    main()
