#!/usr/bin/python3
"""Plots a run's series.csv: kinetic energy, centre-of-mass height and bed top
against time, with the container's displacement for reference. Writes RUN/series.png."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

run = sys.argv[1]
with open(f"{run}/series.csv") as f:
    rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
t = [float(r["time_s"]) for r in rows]
col = lambda k: [float(r[k]) for r in rows]  # noqa: E731

fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
a.semilogy(t, [max(x, 1e-12) for x in col("ke_translational_J")], label="translational")
a.semilogy(t, [max(x, 1e-12) for x in col("ke_rotational_J")], label="rotational")
a.set_ylabel("kinetic energy (J)")
a.legend()
b.plot(t, [1e3 * x for x in col("com_height_m")], label="centre of mass")
b.plot(t, [1e3 * x for x in col("top_height_m")], label="bed top")
b.plot(t, [1e3 * x for x in col("container_offset_z_m")], label="container offset", lw=0.8)
b.set_ylabel("height (mm)")
b.set_xlabel("time (s)")
b.legend()
fig.tight_layout()
fig.savefig(f"{run}/series.png", dpi=110)
print(f"wrote {run}/series.png")
