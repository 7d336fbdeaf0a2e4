#!/usr/bin/python3
"""Tiles a settled bed of the 20000 box (0.2 x 0.08 m, periodic in x and y) TX x TY times into a
larger bed. Its ids are numbered as the placement numbers a bed of that box: slice by slice (3 mm)
across the longer horizontal axis, layer by layer (3 mm) within a slice, then along the other axis.
With CHUNK and GROUP, they are numbered in file order instead: row of tiles after row (y), a row's
tiles in groups of GROUP, and within a group runs of CHUNK particles taking turns across its tiles
(tile after tile with GROUP 1 and CHUNK the tile's size; 63 and 5 made the 1e6 bed of the size
measurements before the placement numbered grains by slices).

usage: bench/bed/tile.py SRC.csv DST.csv TX TY [CHUNK GROUP]"""
import math
import sys

if len(sys.argv) not in (5, 7):
    sys.exit(__doc__)
src, dst, tx_n, ty_n = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
lines = [l for l in open(src) if not l.startswith("#")]
head, rows = lines[0], [l.rstrip("\n").split(",") for l in lines[1:]]
# by name: a run's particle CSV opens with time_s, a hand-made bed may not
col = {name: k for k, name in enumerate(head.rstrip("\n").split(","))}
ID, X, Y, Z = col["id"], col["x"], col["y"], col["z"]
n = len(rows)
chunk, group = (int(sys.argv[5]), int(sys.argv[6])) if len(sys.argv) == 7 else (n, 1)
if tx_n % group:
    sys.exit("tile.py: GROUP must divide TX")
tiled = []
for ty in range(ty_n):
    for g0 in range(0, tx_n, group):
        for c0 in range(0, n, chunk):
            for tx in range(g0, g0 + group):
                for r in rows[c0:c0 + chunk]:
                    out = list(r)
                    out[X] = repr(float(r[X]) + 0.2 * tx)
                    out[Y] = repr(float(r[Y]) + 0.08 * ty)
                    tiled.append(out)
if len(sys.argv) == 5:
    slow, fast = (X, Y) if 0.2 * tx_n >= 0.08 * ty_n else (2, 1)
    cell = lambda v: math.floor(float(v) / 0.003)
    tiled.sort(key=lambda r: (cell(r[slow]), cell(r[Z]), float(r[fast])))
with open(dst, "w") as f:
    f.write(head)
    for k, out in enumerate(tiled):
        out[ID] = str(k)
        f.write(",".join(out) + "\n")
