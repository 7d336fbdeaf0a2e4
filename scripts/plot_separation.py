"""The separator's plots and figures for `tribodem plot` (plot_run.py calls it when a run
has outlets): from departures.csv, splitter.csv and run.json's "flow".

  landing.png      where the grains crossed each outlet with bins, per species, with the bins
  separation.png   each species' purity and recovery in its product against the splitter's
                   position (its product: the side that holds more of it at the bins' split)
  summary.json     "separation": fed, collected, lost and in the domain; each product's
                   purity and recovery by species; the curves of separation.png
"""
import csv
import math

import matplotlib.pyplot as plt
import numpy as np


def _rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def _num(s):
    return float(s) if s not in ("", None) else math.nan


def _finite(x):
    return x if x is not None and math.isfinite(x) else None


def _bins_of(scenario):
    return scenario.get("bin", []) if isinstance(scenario.get("bin", []), list) else []


def describe(sep):
    """Lines for the terminal: each bin's grains with their purity and recovery."""
    lines = [f"separation: fed {sep.get('fed')}, collected {sep.get('collected')}, lost {sep.get('lost')}, "
             f"in the domain {sep.get('in_domain')}"]
    for p in sep.get("products", []):
        if not p.get("bin") or not p.get("mass_kg"):
            continue
        parts = [f"{s['species']} {s['count']} (purity {s['purity']:.4f}, recovery {s['recovery']:.4f})"
                 for s in p["species"] if s.get("count")]
        lines.append(f"  {p['outlet']}/{p['bin']}: " + ", ".join(parts))
    return lines


def separation(run, summary, wrote):
    """Adds summary["separation"] and writes landing.png and separation.png (when there are bins)."""
    flow = run.meta.get("flow") or {}
    sep = {key: flow.get(key) for key in ("fed", "collected", "lost", "in_domain")}
    sep["fed_species"] = flow.get("fed_species", [])
    sep["products"] = flow.get("products", [])
    summary["separation"] = sep
    bins = _bins_of(run.scenario)
    departures = _rows(run.file("departures.csv"))
    if not bins:
        return
    outlet = bins[0].get("outlet") or (run.scenario.get("outlet") or [{}])[0].get("name")
    axis = bins[0].get("axis", "x")
    names = list(dict.fromkeys(d["species"] for d in departures))
    fig, ax = plt.subplots(figsize=(7, 4))
    edges = sorted({b["from"] for b in bins} | {b["to"] for b in bins})
    grid = np.linspace(edges[0], edges[-1], 61)
    for name in names:
        x = [float(d[axis]) for d in departures if d["species"] == name and d["outlet"] == outlet]
        ax.hist(x, bins=grid, histtype="step", linewidth=1.6, label=f"{name} ({len(x)})")
    for e in edges:
        ax.axvline(e, color="0.5", linewidth=0.8, linestyle="--")
    for b in bins:
        ax.text(0.5 * (b["from"] + b["to"]), ax.get_ylim()[1] * 0.95, b["name"], ha="center", va="top", fontsize=8)
    ax.set_xlabel(f"landing {axis} on outlet '{outlet}' (m)")
    ax.set_ylabel("granules")
    ax.legend()
    fig.tight_layout()
    fig.savefig(run.file("landing.png"), dpi=120)
    plt.close(fig)
    wrote.append("landing.png")

    curve = [r for r in _rows(run.file("splitter.csv")) if r["outlet"] == outlet]
    at = np.array([float(r["splitter_m"]) for r in curve])
    split = edges[len(edges) // 2] if len(edges) > 2 else 0.5 * (edges[0] + edges[-1])
    middle = int(np.argmin(abs(at - split)))
    sep["splitter"] = {"outlet": outlet, "axis": axis, "position_m": [float(a) for a in at], "species": {}}
    fig, ax = plt.subplots(figsize=(7, 4))
    for name in names:
        below = _num(curve[middle][f"recovery_below_{name}"])
        side = "below" if below >= _num(curve[middle][f"recovery_above_{name}"]) else "above"
        purity = [_num(r[f"purity_{side}_{name}"]) for r in curve]
        recovery = [_num(r[f"recovery_{side}_{name}"]) for r in curve]
        line, = ax.plot(at, purity, label=f"{name} purity ({side} the splitter)")
        ax.plot(at, recovery, linestyle="--", color=line.get_color(), label=f"{name} recovery")
        sep["splitter"]["species"][name] = {"product": side, "purity": [_finite(p) for p in purity],
                                            "recovery": [_finite(r) for r in recovery],
                                            "at_split": {"position_m": float(at[middle]),
                                                         "purity": _finite(purity[middle]),
                                                         "recovery": _finite(recovery[middle])}}
    ax.axvline(split, color="0.5", linewidth=0.8, linestyle="--")
    ax.set_xlabel(f"splitter position along {axis} (m)")
    ax.set_ylabel("fraction")
    ax.set_ylim(0, 1.02)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(run.file("separation.png"), dpi=120)
    plt.close(fig)
    wrote.append("separation.png")
