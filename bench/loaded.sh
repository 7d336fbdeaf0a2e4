#!/usr/bin/env bash
# The default thread count against one thread on a loaded host: while a CPU-bound
# competitor keeps CPU 0 busy, PAIRS alternating pairs of runs of the bundled PA/PC case,
# shortened to DURATION seconds (settling included): the default (the threads chosen as the
# run goes, src/schedule/thread_choice.hpp) and --threads 1. Prints each run's whole wall time
# and the ratio default / one thread (the target is 1.0 or less), and the median ratio.
# With IDLE=1 there is no competitor: the default's speed-up on an idle host.
#
# usage: bench/loaded.sh          env: PAIRS=3 DURATION=0.1 IDLE=0 TRIBODEM=build/tribodem RUNDIR=runs/loaded
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
tribodem=${TRIBODEM:-build/tribodem}
pairs=${PAIRS:-3}
duration=${DURATION:-0.1}
rundir=${RUNDIR:-runs/loaded}
scenario=examples/pa_pc_vibrated_bed/scenario.toml
mkdir -p "$rundir"

competitor=""
if [[ ${IDLE:-0} != 1 ]]; then
  taskset -c 0 bash -c 'while :; do :; done' &
  competitor=$!
  trap 'kill $competitor 2>/dev/null || true' EXIT
fi

wall() {  # whole process, seconds
  local t0 t1
  t0=$(date +%s.%N)
  "$tribodem" run "$scenario" --out "$rundir/$1" --overwrite --quiet --set simulation.duration="$duration" "${@:2}"
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }'
}

ratios=()
echo "pair  default_s  one_thread_s  ratio"
for ((k = 1; k <= pairs; ++k)); do
  if ((k % 2)); then d=$(wall default); o=$(wall one --threads 1); else o=$(wall one --threads 1); d=$(wall default); fi
  r=$(awk -v d="$d" -v o="$o" 'BEGIN { print d / o }')
  ratios+=("$r")
  printf "%4d  %9.2f  %12.2f  %5.3f\n" "$k" "$d" "$o" "$r"
done
printf "median ratio %.3f (%s)\n" "$(printf '%s\n' "${ratios[@]}" | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')" \
  "$([[ -n $competitor ]] && echo "a competitor on CPU 0" || echo "idle host")"
