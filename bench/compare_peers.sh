#!/usr/bin/env bash
# Side-by-side speed benchmark: tribodem vs LIGGGHTS 3.8 on the same settled vibrated bed,
# tribodem on THREADS OpenMP threads against LIGGGHTS on as many MPI ranks.
#
# usage: bench/compare_peers.sh [N ...]        (default N = 2000 20000; 200000 only if asked)
# env:   REPS=3          repetitions, run alternately tribodem, LIGGGHTS, tribodem, LIGGGHTS, ...
#        STEPS=20000     timed steps per run (dt = 1e-6 s; 20000 = one vibration period)
#        RUNDIR=dir      output folder (default runs/compare_peers_<date>); an existing bed_N is reused
#        TRIBODEM=path   tribodem executable (default build/tribodem)
#        PIN_CPU=k       pin every timed run (both codes) to CPU k with taskset
#        THREADS=1       tribodem threads = LIGGGHTS MPI ranks
# Box per N (periodic x,y, min corner at 0,0; z to 0.15 m): 2000: 40x40 mm, 20000: 200x80 mm, 200000: 400x400 mm.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
py=/usr/bin/python3
reps=${REPS:-3}
threads=${THREADS:-1}
steps=${STEPS:-20000}
tribodem=${TRIBODEM:-build/tribodem}
rundir=${RUNDIR:-runs/compare_peers_$(date +%Y%m%d_%H%M%S)}
sizes=("$@")
[[ ${#sizes[@]} -gt 0 ]] || sizes=(2000 20000)

[[ -x $tribodem ]] || { echo "compare_peers.sh: $tribodem not found or not executable (build it first)" >&2; exit 1; }
[[ -x $py ]] || { echo "compare_peers.sh: $py missing" >&2; exit 1; }
if ! command -v liggghts >/dev/null; then
    echo "compare_peers.sh: installing liggghts" >&2
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq liggghts >/dev/null
fi
mkdir -p "$rundir"
results=$rundir/results.csv
echo "n,rep,code,ns_per_particle_step,loop_s" >"$results"
pin=()
[[ -n ${PIN_CPU:-} ]] && pin=(taskset -c "$PIN_CPU")

box_for() {  # N -> "LX LY" in metres
    case $1 in
        2000) echo "0.04 0.04" ;;
        20000) echo "0.2 0.08" ;;
        200000) echo "0.4 0.4" ;;
        *) echo "compare_peers.sh: no box defined for N=$1 (use 2000, 20000 or 200000)" >&2; return 1 ;;
    esac
}

json_ns() {  # run.json -> value of "ns_per_particle_step"
    "$py" - "$1" <<'PY'
import re, sys
m = re.search(r'"ns_per_particle_step"\s*:\s*([-+0-9.eE]+)', open(sys.argv[1]).read())
if not m:
    sys.exit("compare_peers.sh: no ns_per_particle_step in " + sys.argv[1])
print(m.group(1))
PY
}

for n in "${sizes[@]}"; do
    read -r lx ly <<<"$(box_for "$n")"
    size="[$lx,$ly,0.15]"
    bed=$rundir/bed_$n/particles/000000.csv
    if [[ ! -s $bed ]]; then
        echo "== N=$n: settling the bed ($size)" >&2
        rm -rf "$rundir/bed_$n"
        "$tribodem" run bench/bed/scenario.toml --out "$rundir/bed_$n" --quiet \
            --set "species.0.count=$n" --set "container.size=$size"
        [[ -s $bed ]] || { echo "compare_peers.sh: tribodem wrote no $bed" >&2; exit 1; }
    else
        echo "== N=$n: reusing $bed" >&2
    fi
    for ((r = 1; r <= reps; r++)); do
        out=$rundir/ours_${n}_$r
        rm -rf "$out"
        ${pin[@]+"${pin[@]}"} "$tribodem" run bench/bed/vibrate.toml --out "$out" --quiet --threads "$threads" \
            --set "placement.from_csv=$bed" --set "container.size=$size" --set "simulation.steps=$steps"
        ns=$(json_ns "$out/run.json")
        echo "$n,$r,tribodem,$ns," >>"$results"
        echo "   N=$n rep $r tribodem ns_per_particle_step=$ns" >&2

        line=$(RANKS=$threads BOX_X0=0 BOX_X1=$lx BOX_Y0=0 BOX_Y1=$ly LIGGGHTS_LOG=$rundir/liggghts_${n}_$r.log \
            bench/liggghts/run_liggghts.sh "$bed" "$steps")
        ns=$(sed -n 's/.*ns_per_particle_step=\([^ ]*\).*/\1/p' <<<"$line")
        loop=$(sed -n 's/.*loop_s=\([^ ]*\).*/\1/p' <<<"$line")
        echo "$n,$r,liggghts,$ns,$loop" >>"$results"
        echo "   N=$n rep $r $line" >&2
    done
done

{
    echo "# tribodem ($threads threads) vs LIGGGHTS 3.8 ($threads MPI ranks), $steps steps, dt = 1e-6 s, $reps alternating repetitions"
    echo "# date: $(date -u '+%Y-%m-%d %H:%M:%S UTC')   host: $(hostname)   cpu: $(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -1)${PIN_CPU:+   pinned to CPU $PIN_CPU}"
    "$py" - "$results" <<'PY'
import csv, statistics as st, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ns = sorted({int(r["n"]) for r in rows})
print("%8s | %28s | %28s | %6s %15s" % ("N", "tribodem ns/(particle step)", "LIGGGHTS ns/(particle step)", "ratio", "ratio per rep"))
print("%8s | %8s %9s %9s | %8s %9s %9s | %6s %15s" % ("", "median", "min", "max", "median", "min", "max", "ours/L", "min..max"))
for n in ns:
    get = lambda code: {int(r["rep"]): float(r["ns_per_particle_step"]) for r in rows if int(r["n"]) == n and r["code"] == code}
    a, b = get("tribodem"), get("liggghts")
    ra = [a[k] / b[k] for k in sorted(a) if k in b]
    print("%8d | %8.1f %9.1f %9.1f | %8.1f %9.1f %9.1f | %6.3f %7.3f..%.3f" % (
        n, st.median(a.values()), min(a.values()), max(a.values()),
        st.median(b.values()), min(b.values()), max(b.values()),
        st.median(a.values()) / st.median(b.values()), min(ra), max(ra)))
PY
    echo "# ratio = median(tribodem) / median(LIGGGHTS); 'per rep' = min..max of tribodem/LIGGGHTS within each alternating pair"
    echo "# raw results: $results"
} | tee "$rundir/table.txt"
