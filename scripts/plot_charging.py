#!/usr/bin/python3
"""Reads a run's species.csv, fits q(t) = q_sat (1 - exp(-t / tau)) to the
charge-to-mass ratio of each species (least squares: tau on a fine grid, q_sat
linear), prints the fit and writes RUN/charging.png and RUN/charging_fit.json."""
import csv
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

run = sys.argv[1]
with open(f"{run}/species.csv") as f:
    rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
with open(f"{run}/run.json") as f:
    meta = json.load(f)
speedup = meta.get("charging_speedup", 1.0)

species = sorted({r["species"] for r in rows}, key=[r["species"] for r in rows].index)
fits = {}
fig, ax = plt.subplots(figsize=(8, 4.5))
for name in species:
    t = np.array([float(r["time_s"]) for r in rows if r["species"] == name])
    q = np.array([float(r["charge_to_mass_nC_per_g"]) for r in rows if r["species"] == name])
    best = None
    for tau in np.geomspace(max(t[1] if len(t) > 1 else 1e-6, 1e-6) / 10, 10 * t[-1], 2000):
        basis = 1 - np.exp(-t / tau)
        qs = float(basis @ q / (basis @ basis))
        err = float(np.sum((q - qs * basis) ** 2))
        if best is None or err < best[0]:
            best = (err, tau, qs)
    err, tau, qs = best
    rms = math.sqrt(err / len(t))
    fits[name] = {"q_sat_nC_per_g": qs, "tau_s": tau, "rms_residual_nC_per_g": rms,
                  "final_nC_per_g": float(q[-1]),
                  "t63_s": float(next((ti for ti, qi in zip(t, q) if abs(qi) >= 0.63 * abs(qs)), float("nan")))}
    line = ax.plot(t, q, ".", ms=3, label=f"{name}")[0]
    ax.plot(t, qs * (1 - np.exp(-t / tau)), "-", color=line.get_color(),
            label=f"{name} fit: {qs:.3g} nC/g, tau {tau:.3g} s")
ax.axhline(0, color="k", lw=0.5)
ax.set_xlabel(f"simulated time (s); charging sped up {speedup:g}x")
ax.set_ylabel("charge-to-mass ratio (nC/g)")
ax.legend()
fig.tight_layout()
fig.savefig(f"{run}/charging.png", dpi=110)
with open(f"{run}/charging_fit.json", "w") as f:
    json.dump({"charging_speedup": speedup, "species": fits}, f, indent=2)
for name, fit in fits.items():
    print(f"{name}: q_sat = {fit['q_sat_nC_per_g']:.4g} nC/g, tau = {fit['tau_s']:.4g} s "
          f"(rms residual {fit['rms_residual_nC_per_g']:.2g}), final {fit['final_nC_per_g']:.4g} nC/g, "
          f"63 % reached at t = {fit['t63_s']:.3g} s")
print(f"wrote {run}/charging.png and {run}/charging_fit.json")
