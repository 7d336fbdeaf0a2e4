#!/usr/bin/python3
"""Plots and summarises a tribodem run folder (what `tribodem plot RUN` calls).

Writes into RUN:
  charge_to_mass.png  mean charge-to-mass ratio (nC/g) of each species against time,
                      with the fit q(t) = q_sat (1 - exp(-t / tau))
  histograms.png      the charge distribution of each species at a few times
  bed.png             the bed at the last particles CSV, coloured by charge
  series.png          kinetic energy and bed height against time
  summary.json        the fit per species with its uncertainty, collision rates by
                      pair type, the charging speed-up, wall time
"""
import csv
import glob
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def fit_saturation(t, q):
    """Least squares of q = q_sat (1 - exp(-t / tau)): tau on a log grid (q_sat is linear
    in it), refined by Gauss-Newton; the uncertainties from the covariance of the fit."""
    t, q = np.asarray(t, float), np.asarray(q, float)
    if len(t) < 3 or not np.any(q):
        return {"q_sat": 0.0, "tau": float("nan"), "q_sat_err": float("nan"), "tau_err": float("nan"), "rms": 0.0}
    best = None
    for tau in np.geomspace(max(t[1], 1e-9) / 20, 20 * t[-1], 3000):
        basis = 1 - np.exp(-t / tau)
        qs = float(basis @ q / (basis @ basis))
        err = float(np.sum((q - qs * basis) ** 2))
        if best is None or err < best[0]:
            best = (err, qs, tau)
    _, qs, tau = best
    for _ in range(20):
        e = np.exp(-t / tau)
        model = qs * (1 - e)
        jac = np.column_stack([1 - e, -qs * e * t / tau**2])
        step, *_ = np.linalg.lstsq(jac, q - model, rcond=None)
        qs, tau = qs + step[0], max(tau + step[1], 1e-12)
        if abs(step[1]) < 1e-10 * tau:
            break
    e = np.exp(-t / tau)
    resid = q - qs * (1 - e)
    jac = np.column_stack([1 - e, -qs * e * t / tau**2])
    dof = max(len(t) - 2, 1)
    s2 = float(resid @ resid) / dof
    try:
        cov = s2 * np.linalg.inv(jac.T @ jac)
        q_err, tau_err = math.sqrt(max(cov[0, 0], 0)), math.sqrt(max(cov[1, 1], 0))
    except np.linalg.LinAlgError:
        q_err = tau_err = float("nan")
    return {"q_sat": float(qs), "tau": float(tau), "q_sat_err": q_err, "tau_err": tau_err,
            "rms": math.sqrt(float(resid @ resid) / len(t))}


def main(run):
    meta = json.load(open(os.path.join(run, "run.json")))
    speedup = meta.get("charging_speedup", 1.0)
    species_rows = read_csv(os.path.join(run, "species.csv"))
    names = []
    for r in species_rows:
        if r["species"] not in names:
            names.append(r["species"])
    summary = {"run": run, "charging_speedup": speedup, "wall_time_s": meta.get("wall_time_s"),
               "ns_per_particle_step": meta.get("ns_per_particle_step"), "particles": meta.get("particles"),
               "simulated_time_s": meta.get("simulated_time_s"), "species": {}, "collisions": []}

    # charge-to-mass against time, with the fit
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name in names:
        rows = [r for r in species_rows if r["species"] == name]
        t = [float(r["time_s"]) for r in rows]
        q = [float(r["charge_to_mass_nC_per_g"]) for r in rows]
        fit = fit_saturation(t, q)
        t63 = next((ti for ti, qi in zip(t, q) if fit["q_sat"] and qi / fit["q_sat"] >= 0.63), None)
        summary["species"][name] = {
            "count": int(rows[-1]["count"]), "final_charge_to_mass_nC_per_g": q[-1],
            "final_mean_charge_C": float(rows[-1]["mean_charge_C"]),
            "q_sat_nC_per_g": fit["q_sat"], "q_sat_uncertainty_nC_per_g": fit["q_sat_err"],
            "tau_s": fit["tau"], "tau_uncertainty_s": fit["tau_err"], "fit_rms_nC_per_g": fit["rms"],
            "tau_real_time_s": fit["tau"] * speedup, "t63_s": t63}
        line = ax.plot(t, q, ".", ms=3)[0]
        tt = np.linspace(0, t[-1], 300)
        ax.plot(tt, fit["q_sat"] * (1 - np.exp(-tt / fit["tau"])), "-", color=line.get_color(),
                label=f"{name}: q_sat = {fit['q_sat']:.3g} nC/g, tau = {fit['tau']:.3g} s")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel(f"time (s); charging sped up {speedup:g} times: the charge axis stands for {speedup:g} x this")
    ax.set_ylabel("charge-to-mass ratio (nC/g)")
    ax.set_title("mean charge-to-mass ratio per species, dots: run, lines: fit")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(run, "charge_to_mass.png"), dpi=110)
    plt.close(fig)

    # charge distributions at a few times
    hist_files = sorted(glob.glob(os.path.join(run, "histograms", "*.csv")))
    if hist_files:
        picks = sorted({hist_files[int(round(k * (len(hist_files) - 1) / 3))] for k in range(4)})
        fig, axes = plt.subplots(1, len(picks), figsize=(3.2 * len(picks), 3.2), sharey=True, squeeze=False)
        for ax, path in zip(axes[0], picks):
            with open(path) as f:
                title = f.readline().strip("# \n")
            rows = read_csv(path)
            for name in names:
                sel = [r for r in rows if r["species"] == name]
                lo = np.array([float(r["bin_low_C"]) for r in sel]) * 1e12
                hi = np.array([float(r["bin_high_C"]) for r in sel]) * 1e12
                ax.stairs([int(r["count"]) for r in sel], np.append(lo, hi[-1]), label=name)
            ax.set_title(title.replace("charge histogram at ", ""), fontsize=9)
            ax.set_xlabel("charge (pC)")
        for ax in axes[0]:  # one charge axis for all: the range of the latest histogram
            ax.set_xlim(axes[0][-1].get_xlim())
        axes[0][0].set_ylabel("granules")
        axes[0][0].legend()
        fig.tight_layout()
        fig.savefig(os.path.join(run, "histograms.png"), dpi=110)
        plt.close(fig)

    # the bed, coloured by charge
    csvs = sorted(glob.glob(os.path.join(run, "particles", "*.csv")))
    if csvs:
        rows = read_csv(csvs[-1])
        x = np.array([float(r["x"]) for r in rows]) * 1e3
        y = np.array([float(r["y"]) for r in rows]) * 1e3
        z = np.array([float(r["z"]) for r in rows]) * 1e3
        q = np.array([float(r["charge"]) for r in rows]) * 1e12
        lim = max(np.max(np.abs(q)), 1e-30)
        fig = plt.figure(figsize=(6.5, 5.5))
        ax = fig.add_subplot(projection="3d")
        sc = ax.scatter(x, y, z, c=q, cmap="coolwarm", vmin=-lim, vmax=lim, s=12, depthshade=False)
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.set_zlabel("z (mm)")
        ax.set_title(f"bed at the last snapshot ({os.path.basename(csvs[-1])}), colour: charge")
        fig.colorbar(sc, ax=ax, shrink=0.6, label="charge (pC)")
        fig.tight_layout()
        fig.savefig(os.path.join(run, "bed.png"), dpi=110)
        plt.close(fig)

    # kinetic energy and bed height
    series = read_csv(os.path.join(run, "series.csv"))
    t = [float(r["time_s"]) for r in series]
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    a.semilogy(t, [max(float(r["ke_translational_J"]), 1e-12) for r in series], label="translational")
    a.semilogy(t, [max(float(r["ke_rotational_J"]), 1e-12) for r in series], label="rotational")
    a.set_ylabel("kinetic energy (J)")
    a.legend()
    b.plot(t, [1e3 * float(r["com_height_m"]) for r in series], label="centre of mass")
    b.plot(t, [1e3 * float(r["top_height_m"]) for r in series], label="bed top")
    b.plot(t, [1e3 * float(r["container_offset_z_m"]) for r in series], label="container offset", lw=0.8)
    b.set_ylabel("height (mm)")
    b.set_xlabel("time (s)")
    b.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(run, "series.png"), dpi=110)
    plt.close(fig)

    coll = os.path.join(run, "collisions.csv")
    if os.path.exists(coll):
        for r in read_csv(coll):
            summary["collisions"].append({
                "pair": r["pair"], "collisions": int(r["collisions"]),
                "per_particle_per_s": float(r["rate_first_per_s"]),
                "mean_peak_contact_area_m2": float(r["mean_peak_contact_area_m2"])})
    with open(os.path.join(run, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    for name, s in summary["species"].items():
        print(f"{name}: q_sat = {s['q_sat_nC_per_g']:.4g} +- {s['q_sat_uncertainty_nC_per_g']:.2g} nC/g, "
              f"tau = {s['tau_s']:.4g} +- {s['tau_uncertainty_s']:.2g} s (x{speedup:g} = {s['tau_real_time_s']:.3g} s real), "
              f"final {s['final_charge_to_mass_nC_per_g']:.4g} nC/g")
    print(f"wrote charge_to_mass.png, histograms.png, bed.png, series.png, summary.json in {run}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_run.py RUN")
    main(sys.argv[1])
