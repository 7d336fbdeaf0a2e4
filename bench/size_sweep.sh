#!/usr/bin/env bash
# Cost per particle-step and peak memory from N = 2000 to 1e6, one thread: the vibrated bed of
# bench/bed (10 layers of 3 mm spheres, periodic x,y), its first STEPS steps (the bed at rest on
# the floor, the densest phase; STEPS_1E6 at 1e6, where a step takes 0.1 s), on the beds of
# bench/bed/beds.sh (settled, or reused from RUNDIR, or tiled). ROUNDS rounds run every N in
# turn; the figure of each N is its fastest round (a shared host's slow phases only add), and the
# ratio is the largest over the smallest, with the same ratio within each round beside it. Peak
# RSS by /usr/bin/time.
#
# usage: bench/size_sweep.sh [N ...]   (default 2000 20000 200000 1000000)
# env:   ROUNDS=3 STEPS=1000 STEPS_1E6=300 RUNDIR=runs/size_sweep TRIBODEM=build/tribodem
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
py=/usr/bin/python3
tribodem=${TRIBODEM:-build/tribodem}
rounds=${ROUNDS:-3}
rundir=${RUNDIR:-runs/size_sweep}
sizes=("$@")
[[ ${#sizes[@]} -gt 0 ]] || sizes=(2000 20000 200000 1000000)
[[ -x /usr/bin/time ]] || { echo "size_sweep.sh: needs /usr/bin/time (apt-get install time)" >&2; exit 1; }
mkdir -p "$rundir"

source bench/bed/beds.sh
declare -A bed
for n in "${sizes[@]}"; do bed[$n]=$(bed_for "$n"); done

results=$rundir/results.csv
echo "round,n,steps,ns_per_particle_step,peak_rss_kib" > "$results"
for ((r = 1; r <= rounds; r++)); do
    for n in "${sizes[@]}"; do
        steps=${STEPS:-1000}
        [[ $n -lt 1000000 ]] || steps=${STEPS_1E6:-300}
        out=$rundir/run_$n
        rm -rf "$out"
        /usr/bin/time -f "%M" -o "$out.rss" "$tribodem" run bench/bed/vibrate.toml --out "$out" --quiet --threads 1 \
            --set "placement.from_csv=${bed[$n]}" --set "container.size=$(box_for "$n")" \
            --set "simulation.steps=$steps" --set output.checkpoint_every=0
        ns=$("$py" -c "import json, sys; print(json.load(open(sys.argv[1]))['ns_per_particle_step'])" "$out/run.json")
        echo "$r,$n,$steps,$ns,$(cat "$out.rss")" | tee -a "$results"
    done
done

"$py" - "$results" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
by_n, by_round = {}, {}
for r in rows:
    by_n.setdefault(int(r["n"]), []).append(float(r["ns_per_particle_step"]))
    by_round.setdefault(r["round"], {})[int(r["n"])] = float(r["ns_per_particle_step"])
best = {n: min(v) for n, v in by_n.items()}
print("# one thread, ns per particle-step, fastest of %d rounds" % len(by_round))
for n in sorted(best):
    rss = max(int(r["peak_rss_kib"]) for r in rows if int(r["n"]) == n)
    print("%8d  %7.1f ns  (rounds %s)  peak RSS %d KiB = %.2f KiB a particle" % (
        n, best[n], " ".join("%.1f" % x for x in by_n[n]), rss, rss / n))
within = [max(d.values()) / min(d.values()) for d in by_round.values() if len(d) == len(best)]
print("largest / smallest: %.3f (fastest of each N); within each round %s, median %.3f" % (
    max(best.values()) / min(best.values()), " ".join("%.3f" % x for x in within), statistics.median(within)))
PY
