#!/usr/bin/python3
"""Runs the bundled example briefly, on 1 and on 2 threads, and checks the run
folder: every file a real VTK reader (python3-vtk9's or ParaView's) can read, every CSV
one that pandas.read_csv reads as it is (its first line the header), the series and
particle CSVs consistent, the final state always written, run.json strict JSON,
the progress lines on a pipe, and the two runs identical byte for byte; and that
series.csv and species.csv grow by appending (the bytes written per row do not
grow with the rows, counted as /proc/self/io's wchar, not timed)."""
import csv
import filecmp
import json
import os
import pty
import subprocess
import sys
import tempfile

import pandas

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import Checks  # noqa: E402
from vtk_python import vtk, vtk_to_numpy  # noqa: E402  (python3-vtk9's or ParaView's)

exe, scenario = sys.argv[1], sys.argv[2]
check = Checks()


def run(out, threads):
    cmd = [exe, "run", scenario, "--out", out, "--quiet", "--threads", str(threads),
           "--set", "simulation.duration=0.004", "--set", "placement.settle=0.002", "--set", "simulation.dt=1e-6",
           "--set", "species.0.count=400", "--set", "output.snapshot_every=0.002",
           "--set", "output.particles_csv_every=0.002", "--set", "output.series_every=0.001",
           "--set", "species.0.initial_charge=1e-12"]
    subprocess.run(cmd, check=True)


with tempfile.TemporaryDirectory() as tmp:
    a, b = os.path.join(tmp, "a"), os.path.join(tmp, "b")
    run(a, 1)
    run(b, 2)

    # ParaView collection and snapshots, read back by VTK itself
    reader = vtk.vtkXMLPolyDataReader()
    snaps = sorted(f for f in os.listdir(os.path.join(a, "snapshots")) if f.startswith("particles_"))
    check(len(snaps) == 3, f"3 particle snapshots, found {len(snaps)}")
    for name in snaps:
        reader.SetFileName(os.path.join(a, "snapshots", name))
        reader.Update()
        poly = reader.GetOutput()
        check(poly.GetNumberOfPoints() == 400, f"{name}: 400 points, got {poly.GetNumberOfPoints()}")
        pd = poly.GetPointData()
        for field, comps in [("radius", 1), ("velocity", 3), ("species", 1), ("charge", 1), ("id", 1),
                             ("charge_to_mass_C_per_kg", 1), ("force", 3), ("field", 3)]:
            arr = pd.GetArray(field)
            check(arr is not None and arr.GetNumberOfComponents() == comps, f"{name}: array {field}")
        qm = vtk_to_numpy(pd.GetArray("charge_to_mass_C_per_kg")) if pd.GetArray("charge_to_mass_C_per_kg") else None
        charge = vtk_to_numpy(pd.GetArray("charge"))
        mass = 1140 * 4 / 3 * 3.141592653589793 * 1.5e-3 ** 3  # PA, 1.5 mm
        check(qm is not None and abs(charge).min() > 0 and abs(qm - charge / mass).max() <= 1e-9 * abs(charge / mass).max(),
              f"{name}: array charge_to_mass_C_per_kg is charge over mass")
        names = poly.GetFieldData().GetAbstractArray("species_names")
        check(names is not None and names.GetNumberOfValues() == 1 and names.GetValue(0) == "PA",
              f"{name}: field data species_names = ['PA']")
        radius = vtk_to_numpy(pd.GetArray("radius"))
        check(abs(radius.min() - 1.5e-3) < 1e-12 and abs(radius.max() - 1.5e-3) < 1e-12, f"{name}: radius 1.5 mm")
    # the snapshot matches the particles CSV written at the same time
    reader.SetFileName(os.path.join(a, "snapshots", snaps[-1]))
    reader.Update()
    pts = vtk_to_numpy(reader.GetOutput().GetPoints().GetData())
    with open(os.path.join(a, "particles", "000002.csv")) as f:
        rows = list(csv.DictReader(f))
    check(len(rows) == 400, "400 rows in particles/000002.csv")
    check(abs(float(rows[7]["x"]) - pts[7][0]) < 1e-15 and abs(float(rows[7]["z"]) - pts[7][2]) < 1e-15,
          "CSV and VTK positions agree")
    check(list(rows[0].keys()) == "time_s,id,x,y,z,vx,vy,vz,wx,wy,wz,radius,species,charge".split(","), "CSV columns")
    check(all(abs(float(r["time_s"]) - 0.004) < 1e-12 for r in rows), "particles/000002.csv: time_s is 0.004 s")

    # every CSV reads with pandas.read_csv(path) as it is: its first line is its header
    species_cols = "time_s,species,count,mean_charge_C,charge_to_mass_nC_per_g,std_charge_C,min_charge_C,max_charge_C"
    expected = {"species.csv": species_cols.split(","),
                "collisions.csv": "pair,first,second,collisions,rate_first_per_s,rate_second_per_s,"
                                  "mean_peak_contact_area_m2".split(",")}
    csvs = ["series.csv", "species.csv", "collisions.csv"]
    for sub in ["particles", "histograms"]:
        csvs += sorted(os.path.join(sub, f) for f in os.listdir(os.path.join(a, sub)) if f.endswith(".csv"))
    for rel in csvs:
        frame = pandas.read_csv(os.path.join(a, rel))
        cols = list(frame.columns)
        if rel.startswith("particles"):
            want = "time_s,id,x,y,z,vx,vy,vz,wx,wy,wz,radius,species,charge".split(",")
        elif rel.startswith("histograms"):
            want = "time_s,species,bin_low_C,bin_high_C,count".split(",")
        elif rel == "series.csv":
            want = cols if cols[:2] == ["time_s", "ke_translational_J"] and "force_z-_N" in cols else ["time_s, ..."]
        else:
            want = expected[rel]
        check(cols == want, f"pandas.read_csv({rel}): columns {cols[:4]}..., want {want[:4]}...")
        check(len(frame) > 0 and not frame.isna().all(axis=None), f"pandas.read_csv({rel}): rows with values")

    # a run's particle CSV, time_s column and all, is a bed for another run (placement.from_csv)
    chain = os.path.join(tmp, "chain")
    subprocess.run([exe, "run", scenario, "--out", chain, "--quiet", "--threads", "1",
                    "--set", f'placement.from_csv="{os.path.join(a, "particles", "000002.csv")}"',
                    "--set", "placement.settle=0.0", "--set", "simulation.dt=1e-6", "--set", "simulation.duration=1e-5",
                    "--set", "output.snapshot_every=0.0", "--set", "output.particles_csv_every=1.0"], check=True)
    first = pandas.read_csv(os.path.join(chain, "particles", "000000.csv"))
    check(len(first) == 400 and sorted(first["id"]) == sorted(pandas.read_csv(os.path.join(a, "particles", "000002.csv"))["id"]),
          "placement.from_csv reads a run's particle CSV (its time_s ignored)")


    walls = sorted(f for f in os.listdir(os.path.join(a, "snapshots")) if f.startswith("walls_"))
    reader.SetFileName(os.path.join(a, "snapshots", walls[-1]))
    reader.Update()
    check(reader.GetOutput().GetNumberOfCells() == 5, "5 walls (open top box)")
    cd = reader.GetOutput().GetCellData()
    wall_names = cd.GetAbstractArray("name")
    check(wall_names is not None and [wall_names.GetValue(k) for k in range(5)] == ["x-", "x+", "y-", "y+", "z-"],
          f"walls: cell data name, got {[wall_names.GetValue(k) for k in range(5)] if wall_names else None}")
    check(cd.GetArray("charge") is not None and cd.GetArray("charge").GetNumberOfTuples() == 5, "walls: cell data charge")

    for pvd in ["particles.pvd", "walls.pvd"]:
        col = vtk.vtkXMLCollectionReader() if hasattr(vtk, "vtkXMLCollectionReader") else None
        if col is not None:
            col.SetFileName(os.path.join(a, pvd))
            col.Update()
            check(col.GetNumberOfOutputPorts() >= 1, f"{pvd} readable")
        with open(os.path.join(a, pvd)) as f:
            check(f.read().count("<DataSet") == 3, f"{pvd} lists 3 snapshots")

    with open(os.path.join(a, "series.csv")) as f:
        series = list(csv.DictReader(line for line in f if not line.startswith("#")))
    check(len(series) == 5, f"5 series rows, got {len(series)}")
    check("time_s" in series[0] and "force_z-_N" in series[0], "series columns with units")
    def strict(name):
        raise ValueError(f"run.json holds {name}: not JSON")
    with open(os.path.join(a, "run.json")) as f:
        meta = json.load(f, parse_constant=strict)
    final = meta.get("final_state", {})
    check(final.get("particles_csv") == "particles/000002.csv" and final.get("time_s") == 0.004
          and final.get("particles_vtp") == "snapshots/particles_000002.vtp", f"run.json names the final state: {final}")
    check(meta["status"] == "completed" and meta["ns_per_particle_step"] > 0, "run.json completed with a speed")
    check(meta["resolved_scenario"]["simulation"]["duration"] == 0.004, "run.json holds the resolved scenario")

    # 1 thread and 2 threads: the same files, byte for byte
    for rel in ["series.csv", "particles/000000.csv", "particles/000002.csv", "snapshots/particles_000002.vtp"]:
        check(filecmp.cmp(os.path.join(a, rel), os.path.join(b, rel), shallow=False), f"{rel} identical on 1 and 2 threads")

    # a row every step of a bed of 6: what the run writes per row is the same for 300 and 3000 rows
    def written(rows):
        before = int(open("/proc/self/io").read().split("wchar: ")[1].split()[0])
        subprocess.run([exe, "run", scenario, "--out", os.path.join(tmp, f"rows_{rows}"), "--quiet", "--threads", "1",
                        "--set", "species.0.count=6", "--set", "placement.settle=0.0", "--set", "simulation.dt=1e-6",
                        "--set", f"simulation.duration={rows * 1e-6}", "--set", "output.series_every=1e-6",
                        "--set", "output.snapshot_every=0.0", "--set", "output.particles_csv_every=0.0",
                        "--set", "output.checkpoint_every=0.0"], check=True)
        after = int(open("/proc/self/io").read().split("wchar: ")[1].split()[0])  # (with the child's, once reaped)
        return (after - before) / rows
    few, many = written(300), written(3000)
    check(many < 1.2 * few, f"bytes written per row: {few:.0f} for 300 rows, {many:.0f} for 3000 (appended, not rewritten)")
    # the final state is written whatever the intervals say (here: never)
    last = os.path.join(tmp, "rows_300")
    check(sorted(os.listdir(os.path.join(last, "particles"))) == ["000000.csv"], "the final particles CSV, only")
    check(sorted(f for f in os.listdir(os.path.join(last, "snapshots")) if f.endswith(".vtp"))
          == ["particles_000000.vtp", "walls_000000.vtp"], "the final snapshot, only")
    frame = pandas.read_csv(os.path.join(last, "particles", "000000.csv"))
    check(len(frame) == 6 and abs(frame["time_s"] - 3e-4).max() < 1e-12, "the final particles CSV at t = 0.0003 s")
    with open(os.path.join(last, "run.json")) as f:
        check(json.load(f)["final_state"]["particles_csv"] == "particles/000000.csv", "run.json: the final CSV")

    # progress to a pipe: plain lines (no \r) every tenth, settling included, with q/m; run.json kept current
    out = os.path.join(tmp, "progress")
    proc = subprocess.Popen([exe, "run", scenario, "--out", out, "--threads", "1", "--set", "species.0.count=50",
                             "--set", "placement.settle=0.01", "--set", "simulation.dt=1e-6",
                             "--set", "simulation.duration=0.02", "--set", "output.snapshot_every=0.0",
                             "--set", "output.particles_csv_every=0.0"], stderr=subprocess.PIPE, text=True)
    lines, seen_running = [], None
    for line in proc.stderr:
        lines.append(line)
        if line.startswith("run t = ") and "(50%)" in line and seen_running is None:
            with open(os.path.join(out, "run.json")) as f:
                seen_running = json.load(f)
    check(proc.wait() == 0, "the run with progress lines ends well")
    text = "".join(lines)
    runs = [l for l in lines if l.startswith("run t = ")]
    settles = [l for l in lines if l.startswith("settling t = ")]
    check("\r" not in text, "no carriage return on a pipe")
    check(len(runs) == 10 and "(100%)" in runs[-1], f"10 progress lines for the run, got {len(runs)}")
    check(len(settles) >= 1, f"progress lines while settling, got {len(settles)}")
    check(all("ETA" in l and "q/m PA " in l and "nC/g" in l for l in runs + settles), "progress: ETA and q/m per species")
    check(seen_running is not None and seen_running["status"] == "running"
          and seen_running.get("simulated_time_s", 0) > 0.007, "run.json kept current while running")

    # progress on a terminal: a line rewritten in place (\r), with q/m
    leader, follower = pty.openpty()
    proc = subprocess.Popen([exe, "run", scenario, "--out", os.path.join(tmp, "tty"), "--threads", "1",
                             "--set", "species.0.count=200", "--set", "placement.settle=0.0",
                             "--set", "simulation.dt=1e-6", "--set", "simulation.duration=1.0",
                             "--set", "output.snapshot_every=0.0", "--set", "output.particles_csv_every=0.0",
                             "--set", "output.series_every=0.01"], stdout=follower, stderr=follower)
    os.close(follower)
    shown = b""
    while True:
        try:
            chunk = os.read(leader, 4096)
        except OSError:  # (the terminal closed with the run)
            break
        if not chunk:
            break
        shown += chunk
    os.close(leader)
    check(proc.wait() == 0, "the run on a terminal ends well")
    check(b"\r  run t = " in shown and b"q/m PA " in shown, f"a \\r progress line with q/m on a terminal: {shown[-300:]!r}")
    check(many < 1.2 * few, f"bytes written per row: {few:.0f} for 300 rows, {many:.0f} for 3000 (appended, not rewritten)")

check.finish()
