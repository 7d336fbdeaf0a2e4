#!/usr/bin/env bash
# A/B timing of two tribodem executables on a noisy shared machine: A and B run at the same time, each
# pinned to one CPU (taskset), and swap CPUs at every repetition. Both see the same phase of the host
# (which here swings by a third within minutes), and the swap cancels a CPU that is faster than the
# other. Prints B/A of ns per particle-step for each repetition, the median and the geometric mean.
# Use an even REPS. The two runs share the memory bus and the last-level cache, so a change that
# saves memory traffic shows a little more here than alone: confirm a gain on whole runs.
#
# usage: bench/ab_concurrent.sh REPS EXE_A EXE_B SCENARIO [run options...]
#   e.g. bench/ab_concurrent.sh 6 /tmp/old/tribodem build/tribodem bench/bed/vibrate.toml \
#          --set placement.from_csv=runs/bed_200000.csv --set "container.size=[0.4,0.4,0.15]" \
#          --set simulation.steps=500 --set output.checkpoint_every=0
# env: CPUS="0 1"  the two CPUs; OUT=dir  scratch folder (default a temporary one, removed at the end)
set -euo pipefail
[ $# -ge 4 ] || { sed -n 2,13p "$0"; exit 2; }
reps=$1 a=$2 b=$3
shift 3
read -r cpu0 cpu1 <<< "${CPUS:-0 1}"
out=${OUT:-$(mktemp -d)}
[ -n "${OUT:-}" ] || trap 'rm -rf "$out"' EXIT
ns() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['ns_per_particle_step'])" "$1/run.json"; }
ratios=()
for ((r = 1; r <= reps; r++)); do
  if ((r % 2)); then ca=$cpu0 cb=$cpu1; else ca=$cpu1 cb=$cpu0; fi
  rm -rf "$out/a" "$out/b"
  taskset -c "$ca" "$a" run "$@" --out "$out/a" --quiet --threads 1 > "$out/a.log" 2>&1 &
  pa=$!
  taskset -c "$cb" "$b" run "$@" --out "$out/b" --quiet --threads 1 > "$out/b.log" 2>&1 &
  pb=$!
  wait "$pa" || { echo "A failed:"; cat "$out/a.log"; exit 1; }
  wait "$pb" || { echo "B failed:"; cat "$out/b.log"; exit 1; }
  na=$(ns "$out/a") nb=$(ns "$out/b")
  ratio=$(python3 -c "print('%.4f' % ($nb / $na))")
  ratios+=("$ratio")
  echo "rep $r (A on CPU $ca): A $na ns, B $nb ns, B/A $ratio"
done
printf '%s\n' "${ratios[@]}" | python3 -c '
import math, statistics, sys
v = [float(x) for x in sys.stdin]
print("B/A median %.4f, geometric mean %.4f over %d repetitions" % (statistics.median(v), math.exp(sum(map(math.log, v)) / len(v)), len(v)))'
