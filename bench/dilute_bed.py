#!/usr/bin/python3
"""Writes a dilute falling cloud for bench/dilute.sh: N spheres of radius R scattered at random,
without overlap, in the box [0, LX] x [0, LY) x [ZLO, ZHI] (m), periodic in y, each falling at
vz uniform in [-3, -1] m/s with vx, vy uniform in [-0.1, 0.1] m/s, as the particle CSV that
placement.from_csv reads. No two grains start closer than GAP (m) between surfaces, none nearer a
side wall than GAP, so the run starts with no contact.

usage: bench/dilute_bed.py OUT.csv [N LX LY ZLO ZHI R GAP SEED]
       defaults 10000 0.4 0.1 0.25 0.99 0.0015 0.0005 1"""
import sys

import numpy as np

if len(sys.argv) not in (2, 10):
    sys.exit(__doc__)
out = sys.argv[1]
n, lx, ly, zlo, zhi, r, gap, seed = 10000, 0.4, 0.1, 0.25, 0.99, 0.0015, 0.0005, 1
if len(sys.argv) == 10:
    n, seed = int(sys.argv[2]), int(sys.argv[9])
    lx, ly, zlo, zhi, r, gap = map(float, sys.argv[3:9])
rng = np.random.default_rng(seed)
near = 2 * r + gap  # closest centres allowed
# candidates land in cells of side >= near; a candidate is checked against the 27 cells around it
cells = [max(1, int(length // near)) for length in (lx, ly, zhi - zlo)]
side = [length / c for length, c in zip((lx, ly, zhi - zlo), cells)]
grid = {}
pts = []
tries = 0
while len(pts) < n:
    tries += 1
    if tries > 100 * n:
        sys.exit(f"dilute_bed.py: could place only {len(pts)} of {n} grains: the box is too full")
    p = np.array([rng.uniform(r + gap, lx - r - gap), rng.uniform(0, ly), rng.uniform(zlo, zhi)])
    c = (int(p[0] // side[0]), int(p[1] // side[1]) % cells[1], int((p[2] - zlo) // side[2]))
    ok = True
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for dz in (-1, 0, 1):
                for q in grid.get((c[0] + dx, (c[1] + dy) % cells[1], c[2] + dz), ()):
                    d = p - q
                    d[1] -= ly * round(d[1] / ly)  # y is periodic
                    ok = ok and d @ d >= near * near
    if ok:
        grid.setdefault(c, []).append(p)
        pts.append(p)
x = np.array(pts)
v = np.column_stack([rng.uniform(-0.1, 0.1, n), rng.uniform(-0.1, 0.1, n), rng.uniform(-3.0, -1.0, n)])
with open(out, "w") as f:
    f.write("id,x,y,z,vx,vy,vz,radius,species,charge\n")
    for k in range(n):
        row = [repr(float(a)) for a in (*x[k], *v[k], r)]  # the shortest digits that read back to the same double
        f.write(f"{k},{','.join(row)},PA,0\n")
