#!/usr/bin/env bash
# Feeders against LIGGGHTS' fix insert/rate/region: the same pour (bench/feeder/: 5000 grains of
# 3 mm at 20000 a second falling 0.4 m onto a floor, periodic sides, dt = 1 us, 300000 steps),
# both on one thread, one after the other in this one call. Prints each code's loop time, the
# ratio tribodem / LIGGGHTS (the same steps and grains: below 1 is faster), and tribodem's ns per
# particle-step (over the grains in the box at each step).
#
# usage: bench/feeder.sh       env: STEPS=300000 TRIBODEM=build/tribodem RUNDIR=runs/feeder PIN_CPU=k
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
tribodem=${TRIBODEM:-build/tribodem}
steps=${STEPS:-300000}
rundir=${RUNDIR:-runs/feeder}
command -v liggghts >/dev/null || { echo "feeder.sh: liggghts not found (apt-get install -y liggghts)" >&2; exit 1; }
pin=()
[[ -n ${PIN_CPU:-} ]] && pin=(taskset -c "$PIN_CPU")
mkdir -p "$rundir/liggghts"

"${pin[@]}" "$tribodem" run bench/feeder/feed.toml --out "$rundir/tribodem" --overwrite --quiet --threads 1 \
    --set simulation.steps="$steps"
read -r t_loop t_ns t_n <<<"$(/usr/bin/python3 -c "import json,sys; r=json.load(open(sys.argv[1])); \
print(r['wall_time_s'], r['ns_per_particle_step'], r['particles'])" "$rundir/tribodem/run.json")"

# LIGGGHTS dies silently (MPI_ABORT before flushing) when stdout is a pipe or file: unbuffer it and read the log
here=$PWD
(cd "$rundir/liggghts" && OMP_NUM_THREADS=1 stdbuf -o0 -e0 "${pin[@]}" liggghts -in "$here/bench/feeder/in.feed.liggghts" \
    -var nsteps "$steps" -log log.liggghts >screen.txt 2>&1)
read -r l_loop l_n <<<"$(awk '/^Loop time of/ {print $4, $12; exit}' "$rundir/liggghts/log.liggghts")"

echo "code       loop_s   grains_at_end"
printf "tribodem  %7.2f   %d   (%.4g ns per particle-step)\n" "$t_loop" "$t_n" "$t_ns"
printf "liggghts  %7.2f   %d\n" "$l_loop" "$l_n"
awk -v t="$t_loop" -v l="$l_loop" 'BEGIN { printf "tribodem / liggghts = %.3f\n", t / l }'
