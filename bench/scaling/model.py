#!/usr/bin/python3
"""The cost of one step under domain decomposition, measured here and projected.

    python3 bench/scaling/model.py results.csv [--table]

results.csv comes from bench/scaling/run_scaling.sh. The script prints the
measured strong scaling (median of the repetitions), then the model below
calibrated on it, projected to 64 and 1024 ranks for 1e6 and 1e8 particles.

Model of one step on one rank holding n = N / P particles (docs/scaling.md):

    T = c n                                  contact work (a pair across a boundary computed once)
      + 2 a_msg 26 + (b_ghost + 1.5 b_pair) g / B
                                             ghost refresh, and the results of the shared pairs sent back:
                                             one message each way to each rank whose region touches
      + s a_red log2(P)                      s agreements (allreduce) per step
      + (a_msg m(P) + b_mig (g + n f) / B) / k_rebuild    migration and new ghosts at each list build
                                             (an all-to-all today: m(P) = P - 1)
      + T_field / k_field                    the granules' field, refreshed every k_field steps

with g the ghosts of a rank: its region's surface times the reach (2 R_max + skin) times the
number density, g = 6 n^(2/3) (rho^(1/3) w) for cubic regions in a deep bed.
"""
import csv
import math
import statistics
import sys

# ---- assumptions (SI units); the measured ones are replaced from results.csv when present
R = 1.5e-3                  # grain radius (m)
SKIN = 0.3e-3               # neighbour skin (m)
PHI = 0.6                   # packing fraction of the bed
W = 2 * R + SKIN            # ghost reach (m)
RHO = PHI / (4 / 3 * math.pi * R ** 3)  # grains per m^3
C_NS = 75.0                 # contact work per particle-step on one core (ns): the 20000 bed's period average
B_GHOST = 80                # bytes per ghost per step (position, two velocities, charge)
B_PAIR = 80                 # bytes per shared pair result (force, two torques, charge)
PAIRS_PER_GHOST = 1.5       # listed pairs between a ghost and the owned particles (half of the ~3 neighbours inward)
B_MIG = 300                 # bytes per particle sent at a build (every array, wall contacts, histories)
MIGRATE_FRACTION = 0.01     # owned particles that change rank per build
K_REBUILD = 60              # steps per neighbour-list build (the vibrated bed)
AGREEMENTS = 3              # allreduces per step: the build test, contact and charge checks
# a cluster: InfiniBand-class network, a core's share of its node's bandwidth
CLUSTER = dict(a_msg=2e-6, a_red=3e-6, bw=1.5e9)
# field: mesh, one evaluation per particle on one core (s), refreshed every K_FIELD steps
T_MESH_PER_PARTICLE = 9e-6  # bench/field: 4.6 us on two cores at 1e5..1e6
K_FIELD = 20
GRID_BYTES_PER_PARTICLE = 130 * 8  # nodes per particle of bench/field's padded grid, doubles
FIELD_GHOSTS = 3.0          # charges within the erfc cut-off (8 R) of a region, per owned one, at 1e4 per rank


def ghosts(n):
    return 6 * n ** (2 / 3) * RHO ** (1 / 3) * W


def step_time(N, P, net, rebuild_messages="all", field="none"):
    n = N / P
    g = ghosts(n) if P > 1 else 0.0
    m_step = 26 if P > 1 else 0
    m_build = (P - 1 if rebuild_messages == "all" else 26) if P > 1 else 0
    lg = math.log2(P) if P > 1 else 0.0
    t = {}
    t["compute"] = C_NS * 1e-9 * n
    t["ghosts"] = 2 * net["a_msg"] * m_step + (B_GHOST + PAIRS_PER_GHOST * B_PAIR) * g / net["bw"]
    t["agree"] = AGREEMENTS * net["a_red"] * lg
    t["rebuild"] = (net["a_msg"] * m_build + B_MIG * (g + MIGRATE_FRACTION * n) / net["bw"]) / K_REBUILD
    if field != "none" and P == 1:
        t["field"] = T_MESH_PER_PARTICLE * N / K_FIELD
    elif field == "today":
        # the grid's solve divides (slabs, then rows after a transpose; two transposes and two brick
        # exchanges per evaluation), the erfc part's sources are the charges near the region
        # (32 bytes each); the exchanges are all-to-all: P - 1 messages each, five per evaluation
        # at most nz ranks share the grid, nz = (130 N)^(1/3) planes
        grid_ranks = min(P, (GRID_BYTES_PER_PARTICLE / 8 * N) ** (1 / 3))
        t["field"] = (T_MESH_PER_PARTICLE * N / grid_ranks + 4 * GRID_BYTES_PER_PARTICLE * N / grid_ranks / net["bw"]
                      + 5 * net["a_msg"] * (P - 1) + 32 * FIELD_GHOSTS * n / net["bw"]) / K_FIELD
    elif field == "next":  # pencils, and messages only to the ranks whose regions or grid parts touch
        t["field"] = (T_MESH_PER_PARTICLE * n + 4 * GRID_BYTES_PER_PARTICLE * n / net["bw"] + 5 * net["a_msg"] * 2 * math.sqrt(P)
                      + 32 * FIELD_GHOSTS * n / net["bw"]) / K_FIELD
    else:
        t["field"] = 0.0
    return t


def measured(path):
    rows = list(csv.DictReader(open(path)))
    groups = {}
    for r in rows:
        groups.setdefault((r["case"], int(r["n"]), int(r["ranks"]), int(r["threads"])), []).append(r)
    out = {}
    for key, rs in sorted(groups.items()):
        med = lambda k: statistics.median(float(r[k]) for r in rs)
        out[key] = {k: med(k) for k in ("ns_per_particle_step", "wall_s", "exchange_s", "rebuild_s", "field_s", "ghosts", "imbalance")}
    return out


def main():
    path = sys.argv[1]
    m = measured(path)
    global C_NS
    base = m.get(("bed", 20000, 1, 1))
    if base:
        C_NS = base["ns_per_particle_step"]
    print("## Measured (medians)\n")
    print("| case | N | ranks x threads | ns/particle-step | speed-up | efficiency | exchange | rebuild | field | ghosts | imbalance |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for (case, n, ranks, threads), v in m.items():
        one = m.get((case, n, 1, 1))
        sp = one["ns_per_particle_step"] / v["ns_per_particle_step"] if one else float("nan")
        w = v["wall_s"] or 1.0
        print(f"| {case} | {n} | {ranks} x {threads} | {v['ns_per_particle_step']:.1f} | {sp:.2f} | {sp / (ranks * threads):.0%} | "
              f"{v['exchange_s'] / w:.1%} | {v['rebuild_s'] / w:.1%} | {v['field_s'] / w:.1%} | {v['ghosts']:.0f} | {v['imbalance']:.3f} |")
    print(f"\n(exchange, rebuild, field: the slowest rank's share of the loop's wall time; c = {C_NS:.1f} ns per particle-step on one core)\n")

    print("## Projected: strong scaling (fixed N), contact-only step, cluster network\n")
    print("| N | ranks | n per rank | ghosts per rank | step (ms) | ns/particle-step x ranks | efficiency | compute | ghosts | agree | rebuild |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for N in (1e6, 1e8):
        t1 = sum(step_time(N, 1, CLUSTER).values())
        for P in (1, 64, 1024):
            t = step_time(N, P, CLUSTER)
            T = sum(t.values())
            print(f"| {N:.0e} | {P} | {N / P:.0f} | {ghosts(N / P) if P > 1 else 0:.0f} | {T * 1e3:.3f} | {T * P / N * 1e9:.1f} | "
                  f"{t1 / (P * T):.0%} | " + " | ".join(f"{t[k] / T:.0%}" for k in ("compute", "ghosts", "agree", "rebuild")) + " |")
    print("\n## Projected: weak scaling (fixed n per rank), from 64 to 1024 ranks\n")
    print("| n per rank | ranks | N | step (ms) | efficiency vs 1 rank | with neighbour-only messages at builds too |")
    print("|---|---|---|---|---|---|")
    for n in (1e6 / 64, 1e8 / 1024):
        t1 = sum(step_time(n, 1, CLUSTER).values())
        for P in (64, 1024):
            T = sum(step_time(n * P, P, CLUSTER).values())
            Tn = sum(step_time(n * P, P, CLUSTER, rebuild_messages="neighbours").values())
            print(f"| {n:.0f} | {P} | {n * P:.0e} | {T * 1e3:.3f} | {t1 / T:.0%} | {t1 / Tn:.0%} |")
    print("\n## Projected: the charged bed with the mesh field (refreshed every 20 steps)\n")
    print("| N | ranks | today (slabs, all-to-all): step (ms), efficiency | pencils, neighbour messages: step (ms), efficiency |")
    print("|---|---|---|---|")
    for N in (1e6, 1e8):
        r1 = sum(step_time(N, 1, CLUSTER, field="today").values())
        for P in (1, 64, 1024):
            a = sum(step_time(N, P, CLUSTER, field="today").values())
            b = sum(step_time(N, P, CLUSTER, field="next").values())
            print(f"| {N:.0e} | {P} | {a * 1e3:.2f}, {r1 / (P * a):.0%} | {b * 1e3:.2f}, {r1 / (P * b):.0%} |")


if __name__ == "__main__":
    main()
