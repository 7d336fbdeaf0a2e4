#!/usr/bin/env bash
# The peers' reference collision (two spheres of 3 mm, 1 m/s head-on, E = 2.4 GPa,
# nu = 0.35, dt = 1e-7 s) in tribodem and LIGGGHTS 3.8, for e = 1, 0.8 and 0.5:
# peak overlap, contact duration (interpolated zero crossings of the overlap),
# restitution, against elastic Hertz theory.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
command -v liggghts >/dev/null || { apt-get install -y -qq liggghts >/dev/null; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for e in 1.0 0.8 0.5; do
  build/tribodem run bench/collision/collision.toml --out "$tmp/ours_$e" --quiet --set contact.restitution=$e
  (cd "$tmp" && stdbuf -o0 liggghts -in "$OLDPWD/bench/collision/in.collision.liggghts" -var e $e -log "log_$e" > /dev/null 2>&1)
done
/usr/bin/python3 - "$tmp" <<'PY'
import csv, glob, math, os, sys
tmp = sys.argv[1]
E, nu, rho, R, v = 2.4e9, 0.35, 1200.0, 1.5e-3, 1.0
es = E / (2 * (1 - nu * nu)); ms = 0.5 * rho * 4 / 3 * math.pi * R**3; rs = R / 2
dmax = (15 * ms * v * v / (16 * es * math.sqrt(rs))) ** 0.4
tc = 2.87 * (ms * ms / (rs * es * es * v)) ** 0.2
def measure(t, d, vr):
    tin = tout = None
    for k in range(1, len(d)):
        if d[k - 1] <= 0 < d[k] and tin is None: tin = t[k] - (t[k] - t[k - 1]) * d[k] / (d[k] - d[k - 1])
        if d[k - 1] > 0 >= d[k] and tin is not None: tout = t[k] - (t[k] - t[k - 1]) * d[k] / (d[k] - d[k - 1]); break
    return max(d), tout - tin, vr[-1]
print(f"theory (elastic Hertz): peak overlap {dmax:.5g} m, contact time {tc:.5g} s")
print(f"{'code':10} {'e asked':>8} {'peak overlap/theory':>20} {'contact time/theory':>20} {'e measured':>11}")
for e in ["1.0", "0.8", "0.5"]:
    t, d, vr = [], [], []
    for f in sorted(glob.glob(f"{tmp}/ours_{e}/particles/*.csv")):
        rows = list(csv.DictReader(open(f)))
        a, b = rows[0], rows[1]
        t.append(len(t) * 1e-7); d.append(2 * R - (float(b["x"]) - float(a["x"]))); vr.append(float(b["vx"]) - float(a["vx"]))
    m = measure(t, d, vr)
    print(f"{'tribodem':10} {e:>8} {m[0] / dmax:20.5f} {m[1] / tc:20.5f} {m[2] / v:11.5f}")
    t, d, vr = [], [], []
    lines = open(f"{tmp}/log_{e}").read().splitlines()
    start = next(i for i, l in enumerate(lines) if l.split()[:2] == ["Step", "Time"])
    for l in lines[start + 1:]:
        p = l.split()
        if len(p) != 4 or not p[0].isdigit(): break
        t.append(float(p[1])); d.append(float(p[2])); vr.append(float(p[3]))
    m = measure(t, d, vr)
    print(f"{'LIGGGHTS':10} {e:>8} {m[0] / dmax:20.5f} {m[1] / tc:20.5f} {m[2] / v:11.5f}")
PY
