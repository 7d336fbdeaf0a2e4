#!/usr/bin/env bash
# Two threads against one on the vibrated bed of bench/bed (the beds of bench/bed/beds.sh): for
# each N, PAIRS alternating pairs of runs, one thread then two, of the first STEPS steps (the bed at
# rest on the floor). Prints each pair's ns per particle-step and speed-up (one thread's time over
# two threads'), and the median with the range. A pair's two runs follow each other within
# seconds, so the host's slow and fast phases, which last minutes, mostly fall on both.
# With JOBS=1 each pair also runs THREADS one-thread jobs at once, each pinned to its own CPU:
# what the host gives independent jobs that share nothing (a virtual machine's CPUs may share a
# core, or the host's other guests), the most THREADS threads could reach on it.
# Each pair also times a cache line's round trip between the first two CPUs (the micro-benchmarks'
# BM_CoreToCoreRoundTrip, when built): a virtual machine's two CPUs sit near or far apart by the
# minute, and the threads' speed-up at N = 20000 follows it (docs/performance.md).
#
# usage: bench/threads.sh [N ...]   (default 20000 200000)
# env:   PAIRS=6 STEPS (default 3000 up to N = 20000, 400 above) THREADS=2 JOBS=0 RUNDIR=runs/size_sweep
#        TRIBODEM=build/tribodem MICRO=build/bench/bench_micro
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
py=/usr/bin/python3
tribodem=${TRIBODEM:-build/tribodem}
pairs=${PAIRS:-6}
threads=${THREADS:-2}
rundir=${RUNDIR:-runs/size_sweep}
sizes=("$@")
[[ ${#sizes[@]} -gt 0 ]] || sizes=(20000 200000)
mkdir -p "$rundir"

source bench/bed/beds.sh
declare -A bed
for n in "${sizes[@]}"; do bed[$n]=$(bed_for "$n"); done

one_run() {  # N THREADS [NAME]: ns per particle-step of one run
    local out=$rundir/threads_run${3:-} steps=${STEPS:-}
    [[ -n $steps ]] || { if (($1 <= 20000)); then steps=3000; else steps=400; fi; }
    rm -rf "$out"
    "$tribodem" run bench/bed/vibrate.toml --out "$out" --quiet --threads "$2" \
        --set "placement.from_csv=${bed[$1]}" --set "container.size=$(box_for "$1")" \
        --set "simulation.steps=$steps" --set output.checkpoint_every=0
    "$py" -c "import json, sys; print(json.load(open(sys.argv[1]))['ns_per_particle_step'])" "$out/run.json"
}

jobs_at_once() {  # N: the mean ns per particle-step of $threads one-thread jobs run at once
    local k pids=()
    for ((k = 0; k < threads; k++)); do
        # (the subshell pins itself; the run it starts inherits the CPU)
        (taskset -p -c "$k" "$BASHPID" > /dev/null && one_run "$1" 1 "_job$k" > "$rundir/threads_job$k.txt") &
        pids+=($!)
    done
    wait "${pids[@]}"
    cat "$rundir"/threads_job*.txt | "$py" -c "import sys; v = [float(l) for l in sys.stdin]; print('%.4f' % (sum(v) / len(v)))"
}

round_trip() {  # a cache line's round trip between CPUs 0 and 1 now, ns (empty without the micro-benchmarks)
    local micro=${MICRO:-build/bench/bench_micro}
    [[ -x $micro ]] || return 0
    "$micro" --benchmark_filter=BM_CoreToCoreRoundTrip --benchmark_format=csv 2> /dev/null |
        "$py" -c "import csv, sys; print('%.0f' % float(list(csv.DictReader(sys.stdin))[0]['ns_per_item']))" || true
}

results=$rundir/threads.csv
echo "n,pair,ns_one,ns_many,speedup,ns_jobs,jobs_ceiling,round_trip_ns" > "$results"
for n in "${sizes[@]}"; do
    for ((r = 1; r <= pairs; r++)); do
        one=$(one_run "$n" 1)
        many=$(one_run "$n" "$threads")
        speedup=$("$py" -c "import sys; print('%.4f' % (float(sys.argv[1]) / float(sys.argv[2])))" "$one" "$many")
        jobs="" ceiling=""
        if [[ ${JOBS:-0} == 1 ]]; then
            rm -f "$rundir"/threads_job*.txt
            jobs=$(jobs_at_once "$n")
            # THREADS jobs at once do THREADS times the work of one in the time each takes
            ceiling=$("$py" -c "import sys; print('%.4f' % (int(sys.argv[3]) * float(sys.argv[1]) / float(sys.argv[2])))" "$one" "$jobs" "$threads")
        fi
        trip=$(round_trip)
        echo "$n,$r,$one,$many,$speedup,$jobs,$ceiling,$trip" >> "$results"
        echo "N=$n pair $r: 1 thread $one ns, $threads threads $many ns: $speedup${jobs:+; $threads jobs at once $jobs ns each: $ceiling}${trip:+; round trip $trip ns}" >&2
    done
done

"$py" - "$results" "$threads" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print("# %s threads against one: ns per particle-step and speed-up, alternating pairs" % sys.argv[2])
for n in sorted({int(r["n"]) for r in rows}):
    mine = [r for r in rows if int(r["n"]) == n]
    s = [float(r["speedup"]) for r in mine]
    one = [float(r["ns_one"]) for r in mine]
    many = [float(r["ns_many"]) for r in mine]
    print("%8d  one %.1f-%.1f ns, %s %.1f-%.1f ns: speed-up %.2f (%.2f-%.2f over %d pairs)" % (
        n, min(one), max(one), sys.argv[2], min(many), max(many), statistics.median(s), min(s), max(s), len(s)))
    c = [float(r["jobs_ceiling"]) for r in mine if r["jobs_ceiling"]]
    if c:
        print("%8s  %s one-thread jobs at once: %.2f times one alone (%.2f-%.2f), the host's ceiling for %s threads;"
              " the threads reach %.2f of it" % ("", sys.argv[2], statistics.median(c), min(c), max(c), sys.argv[2],
                                                 statistics.median([a / b for a, b in zip(s, c)])))
    t = [float(r["round_trip_ns"]) for r in mine if r["round_trip_ns"]]
    if t:
        print("%8s  a cache line's round trip between the CPUs: %.0f ns (%.0f-%.0f)" % ("", statistics.median(t), min(t), max(t)))
PY
