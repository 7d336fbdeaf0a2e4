#!/usr/bin/python3
"""Domain decomposition under mpirun: the same run on 1, 2 and 3 ranks.
- With charging and the mesh field on, every output file is the same byte for
  byte on 1, 2 and 3 ranks, and on 2 ranks of 2 threads each; so is a periodic
  bed, whose periodic directions are cut between the ranks, a bed whose mesh
  short-range part each rank sums from the charges near its region only, and a
  periodic bed over an insulating floor (the mesh's open uniform mode, summed
  over every rank's charges) and one over a grounded floor in a tall box (the
  mesh's grid following the highest grain).
- Settling that ends at rest ends at the same step, with the same bed, on 1 and 3 ranks.
- Particles, walls and ground hold the charge they started with (series.csv).
- A checkpoint written on 2 ranks resumes on 3 (and on 1) to the same files.
- A collision whose particle crosses from one rank's region to the other's
  while in contact keeps its history: the same velocities after it as on one
  rank, and the requested restitution.
- Feeders and outlets: grains fed, waiting for room, leaving and lost give the same
  files (departures.csv, bins.csv, splitter.csv among them) on 1, 2 and 3 ranks, and
  from a checkpoint on 2 ranks resumed on 3."""
import csv
import filecmp
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import Checks  # noqa: E402

exe, mpirun, pa_pc, bed = sys.argv[1:5]
check = Checks()
env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1", OMP_WAIT_POLICY="PASSIVE",
           # containers often forbid the cross-memory attach OpenMPI tries first
           OMPI_MCA_btl_vader_single_copy_mechanism="none")

small = ["--set", 'species.0.mass="1.5 g"', "--set", 'species.1.mass="1.5 g"',
         "--set", "container.size=[0.02, 0.02, 0.04]", "--set", "simulation.duration=0.003",
         "--set", "placement.settle=0.002", "--set", "charging.speedup=100.0", "--set", 'field.solver="mesh"',
         "--set", "field.update_interval=10", "--set", "field.short_range_interval=3", "--set", "output.series_every=0.0002",
         "--set", "output.snapshot_every=0.001", "--set", "output.particles_csv_every=0.001",
         "--set", "neighbor.rebalance_every=500"]


def run(ranks, args, threads=1, what="run"):
    r = subprocess.run([mpirun, "-np", str(ranks), exe] + args + ["--quiet", "--threads", str(threads)],
                       env=env, capture_output=True, text=True)
    if r.returncode != 0:
        print(f"{what} on {ranks} ranks: exit {r.returncode}\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    return r.returncode


def files(d):
    out = []
    for root, _, names in os.walk(d):
        for n in names:
            rel = os.path.relpath(os.path.join(root, n), d)
            if rel not in ("run.json", "scenario.resolved.toml"):
                out.append(rel)
    return sorted(out)


def same(a, b, what, least=6):
    fa, fb = files(a), files(b)
    diff = [f for f in fa if f not in fb or not filecmp.cmp(os.path.join(a, f), os.path.join(b, f), shallow=False)]
    check(len(fa) >= least and fa == fb and not diff,
          f"{what}: {len(fa)} files identical" + (f" (differ: {diff[:3]}, missing: {sorted(set(fa) ^ set(fb))[:3]})" if diff or fa != fb else ""))


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


with tempfile.TemporaryDirectory() as tmp:
    d = {n: os.path.join(tmp, f"bed{n}") for n in (1, 2, 3)}
    for n in (1, 2, 3):
        check(run(n, ["run", pa_pc, "--out", d[n]] + small) == 0, f"charged bed with the mesh field runs on {n} rank(s)")
    info = json.load(open(os.path.join(d[3], "run.json")))
    check(info.get("ranks") == 3 and info.get("load_imbalance", 9) < 1.2,
          f"run.json: {info.get('ranks')} ranks, load imbalance {info.get('load_imbalance')}")
    same(d[1], d[2], "1 and 2 ranks")
    same(d[1], d[3], "1 and 3 ranks")
    # settling that ends at rest (by a sum of fixed-point shares) ends at the same step on any rank count
    rest = ["--set", 'species.0.mass="0.5 g"', "--set", 'species.1.mass="0.5 g"', "--set", "container.size=[0.02, 0.02, 0.04]",
            "--set", "simulation.duration=0.0002", "--set", "placement.settle=1.0", "--set", "placement.settle_window=0.002",
            "--set", "placement.settle_rest_energy=0.001", "--set", "output.particles_csv_every=0.001"]
    r1, r3 = os.path.join(tmp, "rest1"), os.path.join(tmp, "rest3")
    check(run(1, ["run", pa_pc, "--out", r1] + rest) == 0 and run(3, ["run", pa_pc, "--out", r3] + rest) == 0,
          "a bed settling to rest runs on 1 and 3 ranks")
    s1, s3 = (json.load(open(os.path.join(d, "run.json"))).get("settling", {}) for d in (r1, r3))
    exact = ("ended", "time_s", "kinetic_energy_per_mgd")  # (the figures in J are summed in floating point)
    check(s1.get("ended") == "at rest" and all(s1.get(k) == s3.get(k) for k in exact), f"settled at rest after the same time on 1 and 3 ranks: {s1.get('time_s')}, {s3.get('time_s')}")
    first = [filecmp.cmp(os.path.join(r1, "particles", "000000.csv"), os.path.join(r3, "particles", "000000.csv"), shallow=False)]
    check(all(first), "the bed settled to rest is the same at time zero on 1 and 3 ranks")
    hybrid = os.path.join(tmp, "hybrid")
    check(run(2, ["run", pa_pc, "--out", hybrid] + small, threads=2) == 0, "2 ranks of 2 threads run")
    same(d[1], hybrid, "1 rank and 2 ranks x 2 threads")

    # charge: particles + walls + ground, against the first row, to round-off
    series = rows(os.path.join(d[3], "series.csv"))
    charge_cols = [c for c in series[0] if c.startswith("charge_") or c == "particle_charge_C"]
    totals = [sum(float(r[c]) for c in charge_cols) for r in series]
    scale = max(abs(float(r["particle_charge_C"])) for r in series) + 1e-30
    to_walls = sum(abs(float(series[-1][c])) for c in charge_cols if c != "particle_charge_C")
    check(to_walls > 1e-3 * scale and max(abs(t - totals[0]) for t in totals) < 1e-12 * scale,
          f"total charge conserved on 3 ranks: drift {max(abs(t - totals[0]) for t in totals):.2e} C over {len(series)} rows")

    # a short erfc cut-off (3 mm) in a 50 mm box: a rank gets only the charges near
    # its region for the mesh's short-range part (about 110 to 145 of 183 on 3
    # ranks), and the files stay the same
    near = small + ["--set", "field.cutoff=0.003", "--set", "container.size=[0.05, 0.05, 0.04]",
                    "--set", "placement.settle=0.0", "--set", "simulation.duration=0.0015"]
    n1, n3 = os.path.join(tmp, "near1"), os.path.join(tmp, "near3")
    check(run(1, ["run", pa_pc, "--out", n1] + near) == 0 and run(3, ["run", pa_pc, "--out", n3] + near) == 0,
          "the mesh with a 3 mm cut-off runs on 1 and 3 ranks")
    same(n1, n3, "mesh from nearby charges only, 1 and 3 ranks")

    # insulating side walls: the mesh solves in free space (zero-padded open axes, the floor's
    # images on a doubled axis), its snapshots' grid cropped to the charges' reach
    free = small + ["--set", 'container.side_electrical="insulating"']
    f1, f3 = os.path.join(tmp, "free1"), os.path.join(tmp, "free3")
    check(run(1, ["run", pa_pc, "--out", f1] + free) == 0 and run(3, ["run", pa_pc, "--out", f3] + free) == 0,
          "the mesh in free space runs on 1 and 3 ranks")
    same(f1, f3, "mesh in free space, 1 and 3 ranks")

    # periodic in x and y over an insulating floor: the mesh's uniform mode along z is the open
    # one, from a sum over every rank's charges
    open_z = small + ["--set", "container.size=[0.03, 0.03, 0.04]", "--set", 'container.periodic=["x", "y"]',
                      "--set", 'container.electrical="insulating"']
    o1, o3 = os.path.join(tmp, "open1"), os.path.join(tmp, "open3")
    check(run(1, ["run", pa_pc, "--out", o1] + open_z) == 0 and run(3, ["run", pa_pc, "--out", o3] + open_z) == 0,
          "the mesh, periodic over an insulating floor, runs on 1 and 3 ranks")
    same(o1, o3, "mesh periodic over an insulating floor, 1 and 3 ranks")

    # periodic in x and y over a grounded floor, in a tall box: the mesh's grid follows the highest
    # grain, which every rank agrees on
    tall = small + ["--set", "container.size=[0.03, 0.03, 0.08]", "--set", 'container.periodic=["x", "y"]']
    t1, t3 = os.path.join(tmp, "tall1"), os.path.join(tmp, "tall3")
    check(run(1, ["run", pa_pc, "--out", t1] + tall) == 0 and run(3, ["run", pa_pc, "--out", t3] + tall) == 0,
          "the mesh whose grid follows the grains runs on 1 and 3 ranks")
    same(t1, t3, "mesh grid following the grains, 1 and 3 ranks")

    # periodic in x and y, cut between the ranks
    periodic = ["--set", 'container.periodic=["x", "y"]', "--set", "container.size=[0.03, 0.03, 0.06]",
                "--set", "species.0.count=1200", "--set", "simulation.duration=0.003", "--set", "placement.settle=0.002",
                "--set", "output.series_every=0.0005", "--set", "output.snapshot_every=0.001",
                "--set", "output.particles_csv_every=0.001"]
    p1, p3 = os.path.join(tmp, "per1"), os.path.join(tmp, "per3")
    check(run(1, ["run", bed, "--out", p1] + periodic) == 0 and run(3, ["run", bed, "--out", p3] + periodic) == 0,
          "periodic bed runs on 1 and 3 ranks")
    same(p1, p3, "periodic bed, 1 and 3 ranks")

    # a checkpoint on 2 ranks, resumed on 3, and again on 1
    for resume_ranks in (3, 1):
        c = os.path.join(tmp, f"ckpt{resume_ranks}")
        check(run(2, ["run", pa_pc, "--out", c, "--checkpoint-at-step", "2000"] + small) == 0 and
              os.path.exists(os.path.join(c, "checkpoint.bin")), "2 ranks stop at step 2000 with a checkpoint")
        check(run(resume_ranks, ["resume", c]) == 0, f"resumed on {resume_ranks} rank(s)")
        same(d[1], c, f"2 ranks + checkpoint + resume on {resume_ranks}")

    # B (PC) hits A (PA) at rest, off-centre, and they exchange charge. Three
    # particles far off in x and C far off in y place the cut between the ranks
    # 2 um past A's centre: A crosses it mid-contact while B stays behind, so the
    # rank A arrives on had no record of the contact (a pair of two ghosts) and
    # must take A's: the tangential spring and the contact area (for the charge).
    R, gap, v, b = 1.5e-3, 0.2e-3, 0.5, 0.3e-3
    xa, ya = 0.1, 0.1
    xb, yb = xa - ((2 * R) ** 2 - b * b) ** 0.5 - gap, ya - b
    table = os.path.join(tmp, "pair.csv")
    with open(table, "w") as f:
        f.write("id,x,y,z,vx,vy,vz,radius,species\n")
        f.write(f"0,{xa!r},{ya!r},0.1,0,0,0,{R!r},PA\n")
        f.write(f"1,{xb!r},{yb!r},0.1,{v!r},0,0,{R!r},PC\n")
        f.write(f"2,{xa + 2e-6!r},0.13,0.1,0,0,0,{R!r},PA\n")
        for k, x in enumerate((0.15, 0.16, 0.17)):
            f.write(f"{3 + k},{x!r},0.1,0.1,0,0,0,{R!r},PA\n")
    pair = ["--set", f'placement.from_csv="{table}"', "--set", "simulation.gravity=0.0",
            "--set", "container.size=[0.2, 0.2, 0.2]", "--set", "placement.settle=0.0",
            "--set", "simulation.duration=0.0012", "--set", "neighbor.skin=2e-6",
            "--set", "output.particles_csv_every=0.0012", "--set", "output.series_every=0.0001",
            "--set", "output.snapshot_every=0.0", "--set", "neighbor.rebalance_every=1000000000"]
    one, two = os.path.join(tmp, "pair1"), os.path.join(tmp, "pair2")
    check(run(1, ["run", pa_pc, "--out", one] + pair) == 0 and run(2, ["run", pa_pc, "--out", two] + pair) == 0,
          "the crossing collision runs on 1 and 2 ranks")
    migrations = json.load(open(os.path.join(two, "run.json"))).get("migrations", 0)
    check(migrations == 1, f"one particle changed rank during the run ({migrations} migration(s))")
    same(one, two, "crossing collision, 1 and 2 ranks", least=4)
    last = sorted(os.listdir(os.path.join(two, "particles")))[-1]
    after = {r["id"]: r for r in rows(os.path.join(two, "particles", last))}
    # normal restitution along the line of centres at first touch
    nx, ny = (xa - xb) / (2 * R), (ya - yb) / (2 * R)
    rel = (float(after["0"]["vx"]) - float(after["1"]["vx"])) * nx + (float(after["0"]["vy"]) - float(after["1"]["vy"])) * ny
    e = rel / (v * nx)
    q = float(after["0"]["charge"])
    check(abs(e - 0.8) < 0.01, f"restitution of the collision across the ranks: {e:.4f} (requested 0.8)")
    check(q != 0 and q == -float(after["1"]["charge"]), f"the charge it exchanged, {q:.3e} C, is the partner's less")

    # feeders and outlets: grains fed on the root go to their ranks; leavers are gathered in id order
    flow = os.path.join(tmp, "flow.toml")
    with open(flow, "w") as f:
        f.write("""[simulation]
seed = 3
dt = 1e-6
duration = 0.03
[[material]]
name = "PA"
density = 1140
youngs_modulus = 2.7e9
poisson_ratio = 0.39
work_function = "4.3 eV"
[[material]]
name = "PC"
density = 1200
youngs_modulus = 2.4e9
poisson_ratio = 0.37
work_function = "4.8 eV"
[container]
size = [0.06, 0.04, 0.08]
origin = [-0.03, -0.02, 0.0]
periodic = ["y"]
material = "PA"
[[species]]
name = "PA"
material = "PA"
radius = 1.5e-3
[[species]]
name = "PC"
material = "PC"
radius = { distribution = "uniform", min = 1.2e-3, max = 1.6e-3 }
[charging]
enabled = true
speedup = 100
[[feeder]]
name = "up"
species = "PA"
rate = 1000
count = 6
velocity = [0.0, 0.0, 4.0]
inlet_lo = [-0.005, -0.02, 0.06]
inlet_hi = [0.005, 0.02, 0.065]
[[feeder]]
species = "PC"
mass_rate = 1.0
count = 900
charge_to_mass = -5e-6
charge_to_mass_spread = 2e-6
velocity = [0.0, 0.0, -0.8]
velocity_spread = 0.3
inlet_lo = [-0.028, -0.02, 0.03]
inlet_hi = [0.028, 0.02, 0.045]
[[outlet]]
name = "floor"
below = 0.01
[[bin]]
name = "left"
from = -0.03
to = 0.0
[[bin]]
name = "right"
from = 0.0
to = 0.03
[output]
series_every = 0.002
snapshot_every = 0.01
particles_csv_every = 0.01
""")
    fl = {n: os.path.join(tmp, f"flow{n}") for n in (1, 2, 3)}
    for n in (1, 2, 3):
        check(run(n, ["run", flow, "--out", fl[n]]) == 0, f"feeders and outlets run on {n} rank(s)")
    info = json.load(open(os.path.join(fl[3], "run.json"))).get("flow", {})
    check(info.get("collected", 0) > 50 and info.get("in_domain", 0) > 50 and
          info.get("fed") == info.get("collected", 0) + info.get("in_domain", 0) + info.get("lost", 0),
          f"3 ranks: fed {info.get('fed')} = collected {info.get('collected')} + in the domain {info.get('in_domain')} "
          f"+ lost {info.get('lost')}")
    same(fl[1], fl[2], "feeders and outlets, 1 and 2 ranks", least=10)
    same(fl[1], fl[3], "feeders and outlets, 1 and 3 ranks", least=10)
    c = os.path.join(tmp, "flowckpt")
    check(run(2, ["run", flow, "--out", c, "--checkpoint-at-step", "12000"]) == 0 and run(3, ["resume", c]) == 0,
          "feeders and outlets: a checkpoint on 2 ranks resumed on 3")
    same(fl[1], c, "feeders and outlets, 2 ranks + checkpoint + resume on 3", least=10)

check.finish()
