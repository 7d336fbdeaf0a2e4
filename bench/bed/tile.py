#!/usr/bin/python3
"""Tiles a settled bed of the 20000 box (0.2 x 0.08 m, periodic in x and y) TX x TY times into a
larger bed, its ids numbered in file order: row of tiles after row (y), and along a row tile after
tile (x), each tile's particles in their order. With CHUNK and GROUP, a row's tiles go in groups of GROUP, and within a
group runs of CHUNK particles take turns across its tiles (the 1e6 bed of the size measurements:
63 and 5, so that a group's ids run along its 1 m like one bed's rows rather than tile by tile).

usage: bench/bed/tile.py SRC.csv DST.csv TX TY [CHUNK GROUP]"""
import sys

if len(sys.argv) not in (5, 7):
    sys.exit(__doc__)
src, dst, tx_n, ty_n = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
lines = [l for l in open(src) if not l.startswith("#")]
head, rows = lines[0], [l.rstrip("\n").split(",") for l in lines[1:]]
n = len(rows)
chunk, group = (int(sys.argv[5]), int(sys.argv[6])) if len(sys.argv) == 7 else (n, 1)
if tx_n % group:
    sys.exit("tile.py: GROUP must divide TX")
next_id = 0
with open(dst, "w") as f:
    f.write(head)
    for ty in range(ty_n):
        for g0 in range(0, tx_n, group):
            for c0 in range(0, n, chunk):
                for tx in range(g0, g0 + group):
                    for r in rows[c0:c0 + chunk]:
                        out = list(r)
                        out[0] = str(next_id)
                        next_id += 1
                        out[1] = repr(float(r[1]) + 0.2 * tx)
                        out[2] = repr(float(r[2]) + 0.08 * ty)
                        f.write(",".join(out) + "\n")
