#!/usr/bin/python3
"""Write an ASCII STL floor (two triangles, normal +z) covering [X0,X1] x [Y0,Y1] at height Z (default 0).

usage: make_floor_stl.py X0 X1 Y0 Y1 OUT.stl [--z Z]
"""
import argparse
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    for n in ("x0", "x1", "y0", "y1"):
        ap.add_argument(n, type=float)
    ap.add_argument("out")
    ap.add_argument("--z", type=float, default=0.0)
    a = ap.parse_args()
    if not (a.x1 > a.x0 and a.y1 > a.y0):
        sys.exit("make_floor_stl.py: empty rectangle")
    p00, p10, p11, p01 = (a.x0, a.y0), (a.x1, a.y0), (a.x1, a.y1), (a.x0, a.y1)
    with open(a.out, "w") as o:
        o.write("solid floor\n")
        for tri in ((p00, p10, p11), (p00, p11, p01)):  # counter-clockwise seen from +z
            o.write("  facet normal 0 0 1\n    outer loop\n")
            for x, y in tri:
                o.write("      vertex %.9e %.9e %.9e\n" % (x, y, a.z))
            o.write("    endloop\n  endfacet\n")
        o.write("endsolid floor\n")


if __name__ == "__main__":
    main()
