#!/usr/bin/python3
"""Convert a tribodem particle CSV into a LIGGGHTS data file (atom_style granular) or a LAMMPS one (atom_style sphere).

CSV header: id,x,y,z,vx,vy,vz,wx,wy,wz,radius,species,charge (SI units; species ignored, charge only with --charges).
Atoms are renumbered 1..N in file order (LIGGGHTS needs ids > 0); all get type 1.
x and y are wrapped into the periodic box; a z outside [z0, z1) is an error.
The Atoms (id type diameter density x y z) and Velocities (id vx vy vz wx wy wz) lines are the same in both codes;
--format lammps only labels the section "Atoms # sphere" (LIGGGHTS 3.8 rejects that label).
--charges (LAMMPS only) adds a "Charges" section (id q, from the CSV's charge column) for a fix property/atom q:
    fix q all property/atom q ghost yes
    read_data bed.data fix q NULL Charges

usage: csv_to_data.py CSV OUT.data --box x0 x1 y0 y1 z0 z1 [--density 1200] [--format liggghts|lammps] [--charges]
"""
import argparse
import csv
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("out")
    ap.add_argument("--box", nargs=6, type=float, required=True, metavar=("X0", "X1", "Y0", "Y1", "Z0", "Z1"))
    ap.add_argument("--density", type=float, default=1200.0)
    ap.add_argument("--format", choices=("liggghts", "lammps"), default="liggghts")
    ap.add_argument("--charges", action="store_true", help="write a Charges section (LAMMPS, fix property/atom q)")
    a = ap.parse_args()
    if a.charges and a.format != "lammps":
        sys.exit("csv_to_data.py: --charges needs --format lammps (LIGGGHTS has no Coulomb pair style)")
    x0, x1, y0, y1, z0, z1 = a.box
    if not (x1 > x0 and y1 > y0 and z1 > z0):
        sys.exit("csv_to_data.py: bad box %r" % (a.box,))
    lx, ly = x1 - x0, y1 - y0

    need = ["x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "radius"] + (["charge"] if a.charges else [])
    rows = []
    wrapped = 0
    with open(a.csv, newline="") as f:
        rd = csv.DictReader(f)
        missing = [c for c in need if c not in (rd.fieldnames or [])]
        if missing:
            sys.exit("csv_to_data.py: %s lacks columns %s" % (a.csv, missing))
        for r in rd:
            v = {c: float(r[c]) for c in need}
            if not (x0 <= v["x"] < x1 and y0 <= v["y"] < y1):
                wrapped += 1
                v["x"] = x0 + (v["x"] - x0) % lx
                v["y"] = y0 + (v["y"] - y0) % ly
            if not (z0 <= v["z"] < z1):
                sys.exit("csv_to_data.py: particle %s has z=%g outside [%g, %g)" % (r.get("id"), v["z"], z0, z1))
            rows.append(v)
    if not rows:
        sys.exit("csv_to_data.py: no particles in %s" % a.csv)

    g = "%.17g"
    with open(a.out, "w") as o:
        o.write("%s data file from tribodem CSV %s\n\n" % ("LAMMPS" if a.format == "lammps" else "LIGGGHTS", a.csv))
        o.write("%d atoms\n1 atom types\n\n" % len(rows))
        o.write((g + " " + g + " xlo xhi\n") % (x0, x1))
        o.write((g + " " + g + " ylo yhi\n") % (y0, y1))
        o.write((g + " " + g + " zlo zhi\n") % (z0, z1))
        # plain "Atoms" header for LIGGGHTS: 3.8 does not accept a style comment after it
        o.write("\nAtoms # sphere\n\n" if a.format == "lammps" else "\nAtoms\n\n")
        for i, v in enumerate(rows, 1):
            o.write(("%d 1 " + " ".join([g] * 5) + "\n") % (i, 2.0 * v["radius"], a.density, v["x"], v["y"], v["z"]))
        o.write("\nVelocities\n\n")
        for i, v in enumerate(rows, 1):
            o.write(("%d " + " ".join([g] * 6) + "\n") % (i, v["vx"], v["vy"], v["vz"], v["wx"], v["wy"], v["wz"]))
        if a.charges:
            o.write("\nCharges\n\n")
            for i, v in enumerate(rows, 1):
                o.write(("%d " + g + "\n") % (i, v["charge"]))
    if wrapped:
        print("csv_to_data.py: WARNING: %d of %d particles lay outside the x/y box and were wrapped into it "
              "(wrong box?)" % (wrapped, len(rows)), file=sys.stderr)


if __name__ == "__main__":
    main()
