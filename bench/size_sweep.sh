#!/usr/bin/env bash
# Cost per particle-step and peak memory from N = 2000 to 1e6, one thread: the vibrated bed of
# bench/bed (10 layers of 3 mm spheres, periodic x,y), its first STEPS steps (the bed at rest on
# the floor, the densest phase; STEPS_1E6 at 1e6, where a step takes 0.1 s). The 2000 and 20000
# beds are settled (or reused from RUNDIR), the 200000 and 1e6 ones tiled from the 20000 one by
# bench/bed/tile.py (2 x 5 tiles, ids tile after tile; 10 x 5, runs of 63 grains taking turns
# across 5 tiles, the order of the bed the bars were measured on). ROUNDS rounds run every N in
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

box_for() {
    case $1 in
        2000) echo "[0.04,0.04,0.15]" ;;
        20000) echo "[0.2,0.08,0.15]" ;;
        200000) echo "[0.4,0.4,0.15]" ;;
        1000000) echo "[2.0,0.4,0.15]" ;;
        *) echo "size_sweep.sh: no box for N=$1 (2000, 20000, 200000 or 1000000)" >&2; return 1 ;;
    esac
}

settled() {  # N: the settled bed's CSV, settled here when missing
    local bed=$rundir/bed_$1/particles/000000.csv
    if [[ ! -s $bed ]]; then
        echo "== settling the $1 bed" >&2
        rm -rf "$rundir/bed_$1"
        "$tribodem" run bench/bed/scenario.toml --out "$rundir/bed_$1" --quiet \
            --set "species.0.count=$1" --set "container.size=$(box_for "$1")" >&2
    fi
    echo "$bed"
}

tiled() {  # N TX TY [CHUNK GROUP]: the 20000 bed tiled TX x TY times into bed_N.csv (bench/bed/tile.py)
    local out=$rundir/bed_$1.csv
    shift
    if [[ ! -s $out ]]; then
        echo "== tiling the 20000 bed $1 x $2 times" >&2
        "$py" bench/bed/tile.py "$(settled 20000)" "$out" "$@"
    fi
    echo "$out"
}

declare -A bed
for n in "${sizes[@]}"; do
    box_for "$n" > /dev/null
    case $n in
        2000 | 20000) bed[$n]=$(settled "$n") ;;
        200000) bed[$n]=$(tiled 200000 2 5) ;;
        1000000) bed[$n]=$(tiled 1000000 10 5 63 5) ;;  # the order of the bed the bars were measured on
    esac
done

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
