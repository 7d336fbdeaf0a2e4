#!/usr/bin/python3
"""Plots and summarises a tribodem run folder (what `tribodem plot RUN` calls).

Writes into RUN:
  charge_to_mass.png        mean charge-to-mass ratio (nC/g) of each species against time,
                            with the fitted model and its status (saturated, not saturated,
                            rises then falls)
  histograms.png            the charge distribution of each species at a few times after t = 0
  histograms_q_over_m.png   the same for each particle's charge over its mass (nC/g)
  bed.png                   a side view (x-z) of a slab through the middle of the bed at the
                            last particles CSV, coloured by charge, one panel per species
  wall_effects.png          q/m against the distance to the nearest wall, per species
  series.png                kinetic energy and bed height against time
  landing.png, separation.png   with outlets and bins: see plot_separation.py
  summary.json              per species: the fit with uncertainties, its rms residual, a status,
                            the peak and the last value; collision rates by pair type, the
                            charging speed-up, wall time (strict JSON: null, never NaN); with
                            outlets, "separation": purity and recovery (plot_separation.py)

A running or interrupted run (or one with files missing or cut short) is plotted as far
as its files go; what is missing is said on stderr and in summary.json's "missing".
"""
import csv
import glob
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_separation import describe, separation  # noqa: E402


def read_csv(path):
    """The rows of a CSV (lines starting with # skipped); a row cut short (a run still
    writing) or with an empty field is left out."""
    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    return [r for r in rows if None not in r.values() and "" not in r.values() and None not in r]


def finite(x):
    """x as a float, or None where it is NaN, infinite or missing (JSON has no NaN)."""
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def fit_saturation(t, q):
    """Least squares of q = q_sat (1 - exp(-t / tau)): tau on a log grid (q_sat is linear
    in it), refined by Gauss-Newton; the uncertainties from the covariance of the fit."""
    t, q = np.asarray(t, float), np.asarray(q, float)
    if len(t) < 3 or not np.any(q) or t[-1] <= 0:
        return {"q_sat": 0.0, "tau": float("nan"), "q_sat_err": float("nan"), "tau_err": float("nan"), "rms": 0.0}
    best = None
    tpos = t[t > 0]
    for tau in np.geomspace(max(tpos[0], 1e-9) / 20, 20 * t[-1], 3000):
        basis = 1 - np.exp(-t / tau)
        qs = float(basis @ q / (basis @ basis))
        err = float(np.sum((q - qs * basis) ** 2))
        if best is None or err < best[0]:
            best = (err, qs, tau)
    _, qs, tau = best
    err = best[0]
    for _ in range(20):
        e = np.exp(-t / tau)
        model = qs * (1 - e)
        jac = np.column_stack([1 - e, -qs * e * t / tau**2])
        step, *_ = np.linalg.lstsq(jac, q - model, rcond=None)
        for damp in (1, 0.5, 0.25, 0.125):  # a step that makes the fit worse is shortened, or not taken
            qs_new, tau_new = qs + damp * step[0], max(tau + damp * step[1], 1e-12)
            err_new = float(np.sum((q - qs_new * (1 - np.exp(-t / tau_new))) ** 2))
            if err_new <= err:
                break
        if err_new > err:
            break
        qs, tau, err = qs_new, tau_new, err_new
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


def two_exponentials(t, a, tau1, b, tau2):
    return a * (1 - np.exp(-t / tau1)) + b * (1 - np.exp(-t / tau2))


def fit_two_exponentials(t, q):
    """Least squares of q = a (1 - exp(-t/tau1)) + b (1 - exp(-t/tau2)), tau1 < tau2: a fast
    rise and a slower change (b of the other sign: a fall). (tau1, tau2) on a log grid with a
    and b linear, then Gauss-Newton; None when it does not converge to a sane fit."""
    t, q = np.asarray(t, float), np.asarray(q, float)
    if len(t) < 6 or t[-1] <= 0:
        return None
    tpos = t[t > 0]
    grid = np.geomspace(max(tpos[0], 1e-9) / 3, 10 * t[-1], 60)
    best = None
    for i, t1 in enumerate(grid):
        for t2 in grid[i + 1:]:
            basis = np.column_stack([1 - np.exp(-t / t1), 1 - np.exp(-t / t2)])
            coef, *_ = np.linalg.lstsq(basis, q, rcond=None)
            err = float(np.sum((q - basis @ coef) ** 2))
            if best is None or err < best[0]:
                best = (err, np.array([coef[0], t1, coef[1], t2]))
    p = best[1]

    def jacobian(p):
        a, t1, b, t2 = p
        e1, e2 = np.exp(-t / t1), np.exp(-t / t2)
        return np.column_stack([1 - e1, -a * e1 * t / t1**2, 1 - e2, -b * e2 * t / t2**2])

    for _ in range(50):
        r = q - two_exponentials(t, *p)
        step, *_ = np.linalg.lstsq(jacobian(p), r, rcond=None)
        new = p + step
        new[1], new[3] = max(new[1], 1e-12), max(new[3], 1e-12)
        if np.sum((q - two_exponentials(t, *new)) ** 2) > np.sum(r**2):
            break  # keep the grid's (or the last) better point
        p = new
        if np.all(np.abs(step) <= 1e-10 * (np.abs(p) + 1e-30)):
            break
    if p[1] > p[3]:
        p = np.array([p[2], p[3], p[0], p[1]])
    resid = q - two_exponentials(t, *p)
    dof = max(len(t) - 4, 1)
    try:
        cov = float(resid @ resid) / dof * np.linalg.inv(jacobian(p).T @ jacobian(p))
        err = np.sqrt(np.clip(np.diag(cov), 0, None))
    except np.linalg.LinAlgError:
        err = np.full(4, np.nan)
    return {"a": p[0], "tau1": p[1], "b": p[2], "tau2": p[3], "err": err,
            "rms": math.sqrt(float(resid @ resid) / len(t))}


def analyse(t, q):
    """The mean q/m of one species against time: peak, last value, the fitted model and a
    status. "saturated": q_sat (1 - exp(-t/tau)) fits and has levelled off within the run;
    "rises then falls": the peak stands above the last value by more than the noise (two
    exponentials of opposite sign fitted); "not saturated": still changing at the end (no
    q_sat reported: the saturating fit is shown as a curve only)."""
    t, q = np.asarray(t, float), np.asarray(q, float)
    out = {"points": int(len(t)), "status": "no data", "peak": None, "last": None, "fit": None}
    if len(t) == 0:
        return out
    k = int(np.argmax(np.abs(q)))
    out["peak"] = {"time_s": finite(t[k]), "value_nC_per_g": finite(q[k])}
    out["last"] = {"time_s": finite(t[-1]), "value_nC_per_g": finite(q[-1])}
    if len(t) < 4:
        out["status"] = "too few points"
        return out
    if not np.any(q):
        out["status"] = "uncharged"
        return out
    # the point-to-point noise, from second differences (a smooth trend cancels out)
    noise = float(np.std(np.diff(q, 2)) / math.sqrt(6)) if len(q) > 3 else 0.0
    scale = float(np.max(np.abs(q)))
    single = fit_saturation(t, q)
    sign = 1.0 if q[k] > 0 else -1.0
    drop = sign * (q[k] - q[-1])
    tail = t >= t[-1] - max(t[-1] - t[0], 0) / 3  # the last third of the run
    change = 0.0
    if np.sum(tail) >= 3:
        slope = np.polyfit(t[tail], q[tail], 1)[0]
        change = float(slope * (t[tail][-1] - t[tail][0]))
    margin = max(3 * noise, 0.05 * scale)
    params = {"q_sat_nC_per_g": (single["q_sat"], single["q_sat_err"]), "tau_s": (single["tau"], single["tau_err"])}
    fit = {"model": "saturating", "formula": "q_sat (1 - exp(-t / tau))", "rms_residual_nC_per_g": single["rms"],
           "parameters": params}
    if drop > margin and t[k] < t[-1]:
        double = fit_two_exponentials(t, q)
        out["status"] = "rises then falls"
        if double is not None and double["rms"] < single["rms"]:
            e = double["err"]
            fit = {"model": "two exponentials",
                   "formula": "a (1 - exp(-t / tau1)) + b (1 - exp(-t / tau2))",
                   "rms_residual_nC_per_g": double["rms"],
                   "parameters": {"a_nC_per_g": (double["a"], e[0]), "tau1_s": (double["tau1"], e[1]),
                                  "b_nC_per_g": (double["b"], e[2]), "tau2_s": (double["tau2"], e[3])}}
    elif abs(change) > margin or not (single["tau"] < (t[-1] - t[0]) / 3):
        out["status"] = "not saturated"
        fit["note"] = "still changing at the end of the run: q_sat is an extrapolation, not reached"
    else:
        out["status"] = "saturated"
    # a model whose residual is a tenth of the charge or more does not follow the data: not drawn
    fit["follows_data"] = bool(fit["rms_residual_nC_per_g"] <= max(3 * noise, 0.1 * scale))
    if not fit["follows_data"]:
        if out["status"] == "saturated":
            out["status"] = "not saturated"
        fit["note"] = "the model does not follow the data (its rms residual is a tenth of the charge or more)"
    fit["parameters"] = {n: {"value": finite(v), "uncertainty": finite(u)} for n, (v, u) in fit["parameters"].items()}
    fit["rms_residual_nC_per_g"] = finite(fit["rms_residual_nC_per_g"])
    out["fit"] = fit
    out["noise_nC_per_g"] = finite(noise)
    out["single"] = single
    return out


def model_curve(fit, tt):
    p = {n: v["value"] for n, v in fit["parameters"].items()}
    if any(v is None for v in p.values()):
        return None
    if fit["model"] == "two exponentials":
        return two_exponentials(tt, p["a_nC_per_g"], p["tau1_s"], p["b_nC_per_g"], p["tau2_s"])
    return p["q_sat_nC_per_g"] * (1 - np.exp(-tt / p["tau_s"]))


def fmt_time(t):
    """A time rounded for a title: 0.29999925 s -> 0.3 s, 0.0999995 s -> 0.1 s, 0.0050003 s -> 5 ms."""
    if t is None:
        return "?"
    if t == 0:
        return "0 s"
    if abs(t) < 0.01:
        return f"{float(f'{t * 1e3:.3g}'):g} ms"
    return f"{float(f'{t:.3g}'):g} s"


def hist_time(path):
    """The time of a histogram file: its time_s column (older files: a '# ... t = T s' line)."""
    with open(path) as f:
        first = f.readline()
        if first.startswith("time_s,"):
            row = f.readline().split(",")
            try:
                return float(row[0])
            except ValueError:
                return None
    m = re.search(r"t = ([-0-9.eE+]+) s", first)
    return float(m.group(1)) if m else None


class Run:
    def __init__(self, path):
        self.path = path
        self.missing = []
        self.meta = {}
        try:
            with open(os.path.join(path, "run.json")) as f:
                self.meta = json.load(f)
        except (OSError, ValueError) as e:
            self.missing.append(f"run.json unreadable ({e.__class__.__name__}): no scenario, speed-up taken as 1")
        self.scenario = self.meta.get("resolved_scenario") or {}
        self.status = self.meta.get("status", "unknown")

    def file(self, *parts):
        return os.path.join(self.path, *parts)

    def density_of_species(self):
        """species name -> material density (kg/m^3), from the resolved scenario."""
        mats = {m.get("name"): m.get("density") for m in self.scenario.get("material", [])}
        return {s.get("name"): mats.get(s.get("material")) for s in self.scenario.get("species", [])}

    def particle_csvs(self):
        """The particles CSVs in time order, final.csv (when present) last."""
        numbered = sorted(glob.glob(self.file("particles", "[0-9]*.csv")))
        final = self.file("particles", "final.csv")
        return numbered + ([final] if os.path.exists(final) else [])

    def particle_time(self, path, rows):
        key = column(rows, "time") if rows else None
        if key is not None:
            return finite(rows[0][key])
        name = os.path.basename(path)
        if name == "final.csv":
            return finite(self.meta.get("simulated_time_s"))
        every = finite(self.scenario.get("output", {}).get("particles_csv_every"))
        try:
            return int(name.split(".")[0]) * every if every else None
        except ValueError:
            return None


def column(rows, name, units=("m", "C", "kg", "s")):
    """The column called name, or name with its SI unit (x_m, charge_C, mass_kg); None if absent."""
    for key in (name,) + tuple(f"{name}_{u}" for u in units):
        if key in rows[0]:
            return key
    return None


def particle_arrays(run, path):
    rows = read_csv(path)
    if not rows:
        return None
    d = {}
    for k in ("x", "y", "z", "radius", "charge"):
        key = column(rows, k)
        if key is None:
            raise KeyError(f"no column {k}")
        d[k] = np.array([float(r[key]) for r in rows])
    d["species"] = np.array([r["species"] for r in rows])
    mass = column(rows, "mass")
    if mass is not None:
        d["mass"] = np.array([float(r[mass]) for r in rows])
    else:
        dens = run.density_of_species()
        rho = np.array([dens.get(s) or np.nan for s in d["species"]], float)
        d["mass"] = rho * 4 / 3 * math.pi * d["radius"] ** 3
    d["q_over_m"] = d["charge"] / d["mass"] * 1e6  # C/kg -> nC/g
    d["time"] = run.particle_time(path, rows)
    return d


def plot_charge_to_mass(run, summary, species_rows, names, speedup):
    fig, ax = plt.subplots(figsize=(8.5, 4.8))
    for name in names:
        # (no figures in a row with none of the species in the domain: before a feeder, after the outlets)
        rows = [r for r in species_rows if r["species"] == name and r["charge_to_mass_nC_per_g"] != ""]
        t = np.array([float(r["time_s"]) for r in rows])
        q = np.array([float(r["charge_to_mass_nC_per_g"]) for r in rows])
        a = analyse(t, q)
        single = a.pop("single", None)
        sat = a["status"] == "saturated"
        entry = {"count": int(rows[-1]["count"]) if rows else None, "status": a["status"], "peak": a["peak"],
                 "last": a["last"], "fit": a["fit"], "noise_nC_per_g": a.get("noise_nC_per_g"), "points": a["points"],
                 "final_charge_to_mass_nC_per_g": finite(q[-1]) if len(q) else None,
                 "final_mean_charge_C": finite(rows[-1]["mean_charge_C"]) if rows else None}
        # the saturating fit's values, as before (q_sat only where the run has levelled off)
        if single is not None:
            tau = finite(single["tau"])
            entry.update({"q_sat_nC_per_g": finite(single["q_sat"]) if sat else None,
                          "q_sat_uncertainty_nC_per_g": finite(single["q_sat_err"]) if sat else None,
                          "tau_s": tau, "tau_uncertainty_s": finite(single["tau_err"]),
                          "fit_rms_nC_per_g": finite(single["rms"]),
                          "tau_real_time_s": tau * speedup if tau is not None else None,
                          "t63_s": next((finite(ti) for ti, qi in zip(t, q)
                                         if sat and single["q_sat"] and qi / single["q_sat"] >= 0.63), None)})
        summary["species"][name] = entry
        if not len(t):
            continue
        line = ax.plot(t, q, ".", ms=3)[0]
        label = f"{name}: {a['status']}"
        fit = a["fit"]
        if fit is not None:
            p = {n: v["value"] for n, v in fit["parameters"].items()}
            rms = fit["rms_residual_nC_per_g"]
            if sat:
                label += f", q_sat = {p['q_sat_nC_per_g']:.3g} nC/g, tau = {p['tau_s']:.3g} s"
            elif fit["model"] == "two exponentials":
                label += f" (peak {a['peak']['value_nC_per_g']:.3g} nC/g at {fmt_time(a['peak']['time_s'])})"
            if not sat:
                label += f", last {q[-1]:.3g} nC/g"
            label += f"; fit rms {rms:.2g}"
            tt = np.linspace(0, t[-1], 300)
            curve = model_curve(fit, tt) if fit["follows_data"] else None
            if not fit["follows_data"]:
                label = label.replace("; fit rms", "; no model follows it (saturating fit rms") + ")"
            if curve is not None:
                ax.plot(tt, curve, "-" if sat or fit["model"] != "saturating" else "--", color=line.get_color(),
                        lw=1.2, label=label)
                continue
        ax.plot([], [], color=line.get_color(), label=label)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel(f"time (s); charging sped up {speedup:g} times: the charge axis stands for {speedup:g} x this")
    ax.set_ylabel("charge-to-mass ratio (nC/g)")
    ax.set_title("mean charge-to-mass ratio per species; dots: run, lines: fitted model")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(run.file("charge_to_mass.png"), dpi=110)
    plt.close(fig)


def pick(items, n=4):
    if len(items) <= n:
        return list(items)
    return [items[int(round(k * (len(items) - 1) / (n - 1)))] for k in range(n)]


def histogram_panels(run, out, panels, names, xlabel, title):
    """panels: [(time, {species: (edges, counts)})]; one x range for all, the y axis
    from these (later-than-zero) distributions."""
    lo = min((e[:-1][c > 0].min() for _, h in panels for e, c in h.values() if np.any(c > 0)), default=-1)
    hi = max((e[1:][c > 0].max() for _, h in panels for e, c in h.values() if np.any(c > 0)), default=1)
    pad = 0.05 * (hi - lo) if hi > lo else 1.0
    # (at least 6.6 inches wide, so that the title fits over a single panel)
    fig, axes = plt.subplots(1, len(panels), figsize=(max(6.6, 3.3 * len(panels)), 3.4), sharey=True, squeeze=False)
    for ax, (time, h) in zip(axes[0], panels):
        for i, name in enumerate(names):
            if name in h:
                e, c = h[name]
                ax.stairs(c, e, label=name, color=f"C{i}")
        ax.set_title(f"t = {fmt_time(time)}", fontsize=9)
        ax.set_xlabel(xlabel)
        ax.set_xlim(lo - pad, hi + pad)
        ax.axvline(0, color="k", lw=0.4)
    axes[0][0].set_ylabel("granules per bin")
    axes[0][0].legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(run.file(out), dpi=110)
    plt.close(fig)


def plot_histograms(run, names):
    files = sorted(glob.glob(run.file("histograms", "*.csv")))
    timed = [(hist_time(p), p) for p in files]
    later = [tp for tp in timed if tp[0] is None or tp[0] > 0]  # t = 0: every grain uncharged, one spike
    if not later:
        run.missing.append("histograms/: no histogram after t = 0")
        return
    panels = []
    for time, path in pick(later):
        rows = read_csv(path)
        h = {}
        for name in names:
            sel = [r for r in rows if r["species"] == name]
            if sel:
                lo = np.array([float(r["bin_low_C"]) for r in sel]) * 1e12
                hi = np.array([float(r["bin_high_C"]) for r in sel]) * 1e12
                h[name] = (np.append(lo, hi[-1]), np.array([int(r["count"]) for r in sel]))
        panels.append((time, h))
    histogram_panels(run, "histograms.png", panels, names, "charge (pC)",
                     "charge per granule (t = 0 left out: every granule starts uncharged)")


def plot_q_over_m_histograms(run, names, snaps):
    later = [d for d in snaps if d["time"] is None or d["time"] > 0]
    if not later:
        run.missing.append("particles/: no particles CSV after t = 0 for histograms_q_over_m.png")
        return
    later = pick(later)
    qm = np.concatenate([d["q_over_m"][np.isfinite(d["q_over_m"])] for d in later])
    if not len(qm):
        run.missing.append("no particle masses (no density in run.json): histograms_q_over_m.png left out")
        return
    lo, hi = float(np.min(qm)), float(np.max(qm))
    if hi <= lo:
        lo, hi = lo - 1, hi + 1
    edges = np.linspace(lo, hi, 41)
    panels = []
    for d in later:
        h = {}
        for name in names:
            v = d["q_over_m"][(d["species"] == name) & np.isfinite(d["q_over_m"])]
            if len(v):
                h[name] = (edges, np.histogram(v, edges)[0])
        panels.append((d["time"], h))
    histogram_panels(run, "histograms_q_over_m.png", panels, names, "q/m per particle (nC/g)",
                     "charge-to-mass ratio per granule (from the particles CSVs)")


def box(run, d):
    c = run.scenario.get("container", {})
    if "size" in c:
        o = np.array(c.get("origin", [0.0, 0.0, 0.0]), float)
        return o, o + np.array(c["size"], float), c.get("open_top", True)
    run.missing.append("no container size in run.json: the box is taken from the particles")
    pts = np.column_stack([d["x"], d["y"], d["z"]])
    return pts.min(0) - d["radius"].max(), pts.max(0) + d["radius"].max(), True


def plot_bed(run, names, d, path):
    lo, hi, _ = box(run, d)
    mid_y = 0.5 * (lo[1] + hi[1])
    r = float(np.median(d["radius"]))
    half = 1.5 * r  # a slab three radii thick: about one layer of grains
    slab = np.abs(d["y"] - mid_y) <= half
    q = d["charge"] * 1e12
    lim = float(np.max(np.abs(q))) if np.any(q) else 1.0
    zmax = max(float(np.max(d["z"][slab] + d["radius"][slab])) if np.any(slab) else hi[2], lo[2] + 4 * r)
    zmax = min(hi[2], zmax + 0.15 * (zmax - lo[2]))
    width = 5.0 if len(names) > 1 else 7.0
    height = min(max(width * (zmax - lo[2]) / (hi[0] - lo[0]), 1.5), 8) + 1.4
    fig, axes = plt.subplots(1, len(names), figsize=(width * len(names) + 1.2, height), sharey=True, squeeze=False,
                             layout="constrained")
    sc = None
    for ax, name in zip(axes[0], names):
        sel = slab & (d["species"] == name)
        # marker size: the grain's diameter in points on this axis
        ax.set_xlim(lo[0] * 1e3, hi[0] * 1e3)
        ax.set_ylim(lo[2] * 1e3, zmax * 1e3)
        ax.set_aspect("equal")
        fig.canvas.draw()
        ppm = ax.get_window_extent().width / ((hi[0] - lo[0]) * 1e3) * 72 / fig.dpi  # points per mm
        order = np.argsort(d["y"][sel])
        sc = ax.scatter(d["x"][sel][order] * 1e3, d["z"][sel][order] * 1e3, c=q[sel][order], cmap="coolwarm",
                        vmin=-lim, vmax=lim, s=(2 * d["radius"][sel][order] * 1e3 * ppm) ** 2,
                        marker="o" if names.index(name) % 2 == 0 else "s", edgecolors="0.3", linewidths=0.3)
        ax.set_title(f"{name}: {int(np.sum(sel))} of {int(np.sum(d['species'] == name))} granules in the slab",
                     fontsize=9)
        ax.set_xlabel("x (mm)")
        ax.plot([lo[0] * 1e3, lo[0] * 1e3, hi[0] * 1e3, hi[0] * 1e3], [zmax * 1e3, lo[2] * 1e3, lo[2] * 1e3, zmax * 1e3],
                color="k", lw=1.5)
    axes[0][0].set_ylabel("z (mm)")
    fig.suptitle(f"the bed at {fmt_time(d['time'])} ({os.path.basename(path)}), side view: the slab "
                 f"|y - {mid_y * 1e3:.3g} mm| <= {half * 1e3:.2g} mm", fontsize=10)
    fig.colorbar(sc, ax=axes[0].tolist(), shrink=0.9, label="charge (pC)")
    fig.savefig(run.file("bed.png"), dpi=110)
    plt.close(fig)


def plot_wall_effects(run, names, d, path):
    lo, hi, open_top = box(run, d)
    pts = np.column_stack([d["x"], d["y"], d["z"]])
    dist = np.concatenate([pts - lo, hi - pts], axis=1)  # x-, y-, z-, x+, y+, z+
    if open_top:
        dist = dist[:, :5]
    near = np.min(dist, axis=1) - d["radius"]  # gap between the grain's surface and the wall
    fig, ax = plt.subplots(figsize=(7, 4.5))
    r = float(np.median(d["radius"]))
    # bins of one diameter: the layers of grains against a wall are a diameter apart
    edges = np.arange(0, max(float(np.max(near)), 2 * r) + 2 * r, 2 * r)
    for i, name in enumerate(names):
        sel = (d["species"] == name) & np.isfinite(d["q_over_m"])
        if not np.any(sel):
            continue
        idx = np.digitize(near[sel], edges) - 1
        v = d["q_over_m"][sel]
        cs, ms, es = [], [], []
        for b in range(len(edges) - 1):
            vb = v[idx == b]
            if len(vb) >= 3:
                cs.append(0.5 * (edges[b] + edges[b + 1]) * 1e3)
                ms.append(vb.mean())
                es.append(vb.std() / math.sqrt(len(vb)))
        ax.errorbar(cs, ms, yerr=es, marker="o" if i % 2 == 0 else "s", ms=4, capsize=2, label=name, color=f"C{i}")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel(f"gap to the nearest wall{'' if not open_top else ' (sides and floor; the top is open)'} (mm)")
    ax.set_ylabel("mean q/m (nC/g), bars: standard error")
    ax.set_title(f"charge against distance to the walls at {fmt_time(d['time'])} ({os.path.basename(path)}), "
                 f"bins of one grain diameter", fontsize=9)
    ax.legend()
    fig.tight_layout()
    fig.savefig(run.file("wall_effects.png"), dpi=110)
    plt.close(fig)


def plot_series(run):
    series = read_csv(run.file("series.csv"))
    if not series:
        run.missing.append("series.csv has no rows: series.png left out")
        return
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
    fig.savefig(run.file("series.png"), dpi=110)
    plt.close(fig)


def attempt(run, what, fn, *args):
    """Runs one plot; a missing or short file is reported, not raised."""
    try:
        fn(*args)
        return True
    except FileNotFoundError as e:
        run.missing.append(f"{what}: {os.path.relpath(e.filename, run.path) if e.filename else e} missing")
    except (KeyError, ValueError, IndexError, OSError) as e:
        run.missing.append(f"{what}: {e.__class__.__name__}: {e}")
    return False


def main(path):
    if not os.path.isdir(path):
        sys.exit(f"plot: {path} is not a run folder")
    run = Run(path)
    meta = run.meta
    speedup = finite(meta.get("charging_speedup")) or 1.0
    summary = {"run": path, "status": run.status, "charging_speedup": speedup,
               "wall_time_s": finite(meta.get("wall_time_s")),
               "ns_per_particle_step": finite(meta.get("ns_per_particle_step")), "particles": meta.get("particles"),
               "simulated_time_s": finite(meta.get("simulated_time_s")), "species": {}, "collisions": [],
               "missing": run.missing}
    if run.status not in ("completed", "unknown"):
        run.missing.append(f"run.json says {run.status!r}: the plots show the run so far")
    wrote = []
    species_rows, names = [], []
    try:
        species_rows = read_csv(run.file("species.csv"))
    except OSError:
        run.missing.append("species.csv missing: no charge-to-mass plot or fit")
    for r in species_rows:
        if r["species"] not in names:
            names.append(r["species"])
    if not names:  # the names from the scenario, for the particle plots
        names = [s.get("name") for s in run.scenario.get("species", []) if s.get("name")]
    if species_rows and attempt(run, "charge_to_mass.png", plot_charge_to_mass, run, summary, species_rows, names,
                                speedup):
        wrote.append("charge_to_mass.png")
    if attempt(run, "histograms.png", plot_histograms, run, names) and os.path.exists(run.file("histograms.png")):
        wrote.append("histograms.png")
    snaps = []
    for p in run.particle_csvs():
        try:
            d = particle_arrays(run, p)
            if d is not None:
                snaps.append((p, d))
        except (OSError, KeyError, ValueError) as e:
            run.missing.append(f"{os.path.relpath(p, path)} unreadable ({e.__class__.__name__}: {e})")
    # final.csv may repeat the last numbered CSV's time: keep one of each time
    snaps = [s for k, s in enumerate(snaps) if k + 1 == len(snaps) or s[1]["time"] is None
             or s[1]["time"] != snaps[k + 1][1]["time"]]
    if snaps:
        pnames = names + [s for s in dict.fromkeys(snaps[-1][1]["species"]) if s not in names]
        for out, fn, args in (("histograms_q_over_m.png", plot_q_over_m_histograms, (run, pnames, [d for _, d in snaps])),
                              ("bed.png", plot_bed, (run, pnames, snaps[-1][1], snaps[-1][0])),
                              ("wall_effects.png", plot_wall_effects, (run, pnames, snaps[-1][1], snaps[-1][0]))):
            before = len(run.missing)
            if attempt(run, out, fn, *args) and len(run.missing) == before or os.path.exists(run.file(out)):
                wrote.append(out)
    else:
        run.missing.append("particles/: no particles CSV: no bed.png, wall_effects.png, histograms_q_over_m.png")
    if attempt(run, "series.png", plot_series, run) and os.path.exists(run.file("series.png")):
        wrote.append("series.png")

    if os.path.exists(run.file("departures.csv")):
        attempt(run, "separation (landing.png, separation.png)", separation, run, summary, wrote)

    coll = run.file("collisions.csv")
    if os.path.exists(coll):
        try:
            for r in read_csv(coll):
                summary["collisions"].append({
                    "pair": r["pair"], "collisions": int(r["collisions"]),
                    "per_particle_per_s": finite(r["rate_first_per_s"]),
                    "mean_peak_contact_area_m2": finite(r["mean_peak_contact_area_m2"])})
        except (KeyError, ValueError) as e:
            run.missing.append(f"collisions.csv: {e.__class__.__name__}: {e}")
    else:
        run.missing.append("collisions.csv missing (written at the end of a run)")
    with open(run.file("summary.json"), "w") as f:
        json.dump(summary, f, indent=2, allow_nan=False)
    wrote.append("summary.json")

    def num(x, spec):
        return "?" if x is None else format(x, spec)

    for name, s in summary["species"].items():
        fit = s.get("fit") or {}
        line = f"{name}: {s['status']}"
        if s["status"] == "saturated":
            line += (f", q_sat = {num(s['q_sat_nC_per_g'], '.4g')} +- {num(s['q_sat_uncertainty_nC_per_g'], '.2g')} nC/g, "
                     f"tau = {num(s['tau_s'], '.4g')} +- {num(s['tau_uncertainty_s'], '.2g')} s "
                     f"(x{speedup:g} = {num(s['tau_real_time_s'], '.3g')} s real)")
        if s.get("peak"):
            line += (f", peak {num(s['peak']['value_nC_per_g'], '.4g')} nC/g at {fmt_time(s['peak']['time_s'])}, "
                     f"last {num(s['last']['value_nC_per_g'], '.4g')} nC/g at {fmt_time(s['last']['time_s'])}")
        if fit:
            line += f"; {fit['model']} fit, rms residual {num(fit['rms_residual_nC_per_g'], '.2g')} nC/g"
        print(line)
    if "separation" in summary:
        print("\n".join(describe(summary["separation"])))
    for m in run.missing:
        print(f"note: {m}", file=sys.stderr)
    print(f"wrote {', '.join(wrote)} in {path}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_run.py RUN")
    main(sys.argv[1])
