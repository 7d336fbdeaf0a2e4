#!/usr/bin/python3
"""The plot script on run folders made up here (no run needed):
- summary.json is strict JSON (no NaN or Infinity) and has per species the fit's
  parameters with uncertainties, its rms residual, a status, the peak and the last value;
- a mean q/m that rises then falls is reported as "rises then falls" (no q_sat), one that
  levels off as "saturated" with its q_sat, one still rising as "not saturated";
- every plot is written, histograms_q_over_m.png and wall_effects.png included;
- a run still running, with files missing or cut short, is plotted without a traceback
  and what is missing is said."""
import json
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import Checks  # noqa: E402

plot = sys.argv[1]
check = Checks()
rng = __import__("random").Random(7)


def strict(text):
    def refuse(name):
        raise ValueError(f"{name} in summary.json")
    return json.loads(text, parse_constant=refuse)


def rise_fall(t):
    return 5.6 * (1 - math.exp(-t / 0.08)) - 1.6 * (1 - math.exp(-t / 0.5))


def make_run(d, status="completed", particles=True, cut=False):
    os.makedirs(os.path.join(d, "histograms"))
    os.makedirs(os.path.join(d, "particles"))
    scenario = {"container": {"size": [0.03, 0.03, 0.04], "origin": [0.0, 0.0, 0.0], "open_top": True},
                "material": [{"name": "PA", "density": 1140.0}, {"name": "PC", "density": 1200.0}],
                "species": [{"name": n, "material": m} for n, m in (("PA", "PA"), ("PC", "PC"), ("PX", "PA"))],
                "output": {"particles_csv_every": 0.1}}
    meta = {"status": status, "charging_speedup": 100, "simulated_time_s": 1.0, "resolved_scenario": scenario}
    json.dump(meta, open(os.path.join(d, "run.json"), "w"))
    lines = ["# made up", "time_s,species,count,mean_charge_C,charge_to_mass_nC_per_g,std_charge_C,min_charge_C,max_charge_C"]
    for k in range(101):
        t = k * 0.01
        for name, q in (("PA", rise_fall(t)),                                                    # peak, then down
                        ("PC", -4.0 * (1 - math.exp(-t / 0.1))),                                   # levels off
                        ("PX", 3.0 * t)):                                                          # still rising
            q += 0.02 * rng.gauss(0, 1) if k else 0
            lines.append(f"{t},{name},100,{q * 1e-11:.6g},{q:.6g},0,0,0")
    text = "\n".join(lines) + "\n"
    if cut:
        text = text[: len(text) // 2] + "0.5,P"  # a row still being written
    open(os.path.join(d, "species.csv"), "w").write(text)
    for k, t in enumerate((0.0, 0.29999925, 0.6, 1.0)):
        rows = ["# charge histogram at t = %r s" % t, "species,bin_low_C,bin_high_C,count"]
        for name in ("PA", "PC", "PX"):
            w = 1e-18 if t == 0 else 1e-12
            for b in range(20):
                lo = (b - 10) * w
                rows.append(f"{name},{lo},{lo + w},{100 if t == 0 and b == 10 else rng.randint(0, 10) if t else 0}")
        open(os.path.join(d, "histograms", f"{k:06d}.csv"), "w").write("\n".join(rows) + "\n")
    if particles:
        for k in range(3):
            rows = ["id,x,y,z,vx,vy,vz,wx,wy,wz,radius,species,charge"]
            for i in range(300):
                x, y, z = rng.uniform(0.0015, 0.0285), rng.uniform(0.0015, 0.0285), rng.uniform(0.0015, 0.02)
                name = ("PA", "PC", "PX")[i % 3]
                q = 0 if k == 0 else (1 if name != "PC" else -1) * 1e-11 * (1 + 10 * min(x, y, z, 0.03 - x, 0.03 - y))
                rows.append(f"{i},{x},{y},{z},0,0,0,0,0,0,0.0015,{name},{q}")
            open(os.path.join(d, "particles", f"{k:06d}.csv"), "w").write("\n".join(rows) + "\n")
    open(os.path.join(d, "series.csv"), "w").write(
        "time_s,ke_translational_J,ke_rotational_J,com_height_m,top_height_m,container_offset_z_m\n"
        + "".join(f"{k * 0.007},1e-5,1e-6,0.01,0.02,0.0\n" for k in range(100)))


with tempfile.TemporaryDirectory() as tmp:
    full = os.path.join(tmp, "full")
    make_run(full)
    r = subprocess.run(["/usr/bin/python3", plot, full], capture_output=True, text=True)
    check(r.returncode == 0, f"plot of a complete run: exit {r.returncode} {r.stderr[-300:]}")
    try:
        summary = strict(open(os.path.join(full, "summary.json")).read())
    except (OSError, ValueError) as e:
        summary = {"species": {}}
        check(False, f"summary.json strict JSON: {e}")
    sp = summary["species"]
    for name in ("PA", "PC", "PX"):
        s = sp.get(name, {})
        fit = s.get("fit") or {}
        params = fit.get("parameters", {})
        check(all(k in s for k in ("status", "peak", "last")) and "value_nC_per_g" in (s.get("peak") or {})
              and "time_s" in (s.get("last") or {}) and fit.get("rms_residual_nC_per_g") is not None
              and params and all({"value", "uncertainty"} <= set(v) for v in params.values()),
              f"{name}: status, peak, last, fit parameters with uncertainties and rms residual")
    pa, pc, px = sp.get("PA", {}), sp.get("PC", {}), sp.get("PX", {})
    check(pa.get("status") == "rises then falls" and pa.get("q_sat_nC_per_g") is None
          and (pa.get("fit") or {}).get("model") == "two exponentials"
          and abs(pa["peak"]["value_nC_per_g"] - max(rise_fall(k / 100) for k in range(101))) < 0.1
          and abs(pa["last"]["value_nC_per_g"] - rise_fall(1.0)) < 0.1,
          f"a rise then fall is reported so: {pa.get('status')}, peak {pa.get('peak')}, last {pa.get('last')}")
    check(pa.get("fit", {}).get("rms_residual_nC_per_g", 1) < 0.05,
          f"the two exponentials follow it: rms {pa.get('fit', {}).get('rms_residual_nC_per_g')}")
    check(pc.get("status") == "saturated" and abs(pc.get("q_sat_nC_per_g", 0) + 4.0) < 0.1
          and abs(pc["fit"]["parameters"]["tau_s"]["value"] - 0.1) < 0.01,
          f"a levelling-off is saturated: q_sat {pc.get('q_sat_nC_per_g')}, status {pc.get('status')}")
    check(px.get("status") == "not saturated" and px.get("q_sat_nC_per_g") is None,
          f"a rise still going is not saturated: {px.get('status')}, q_sat {px.get('q_sat_nC_per_g')}")
    for png in ("charge_to_mass", "histograms", "histograms_q_over_m", "bed", "wall_effects", "series"):
        check(os.path.getsize(os.path.join(full, png + ".png")) > 10000 if os.path.exists(os.path.join(full, png + ".png"))
              else False, f"{png}.png written")

    # a run still going: species.csv cut mid-row, no particles, no collisions.csv, no series rows
    live = os.path.join(tmp, "live")
    make_run(live, status="running", particles=False, cut=True)
    open(os.path.join(live, "series.csv"), "w").write("time_s,ke_translational_J\n")
    r = subprocess.run(["/usr/bin/python3", plot, live], capture_output=True, text=True)
    check(r.returncode == 0 and "Traceback" not in r.stderr, f"plot of a running run: exit {r.returncode} {r.stderr[-300:]}")
    try:
        s = strict(open(os.path.join(live, "summary.json")).read())
        missing = " ".join(s.get("missing", []))
        check("running" in missing and "particles" in missing and "collisions.csv" in missing and "series" in missing,
              f"what is missing is said: {missing[:300]}")
    except (OSError, ValueError) as e:
        check(False, f"summary.json of a running run: {e}")
    # nothing but a run.json (run.json itself unreadable: cut short)
    bare = os.path.join(tmp, "bare")
    os.makedirs(bare)
    open(os.path.join(bare, "run.json"), "w").write('{"status": "runn')
    r = subprocess.run(["/usr/bin/python3", plot, bare], capture_output=True, text=True)
    check(r.returncode == 0 and "Traceback" not in r.stderr and "species.csv missing" in r.stderr,
          f"plot of an empty run folder: exit {r.returncode} {r.stderr[-300:]}")
check.finish()
