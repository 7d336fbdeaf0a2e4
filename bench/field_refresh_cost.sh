#!/usr/bin/env bash
# What the granules' own field costs at default settings: the bundled PA/PC vibrated bed
# (examples/pa_pc_vibrated_bed/scenario.toml, charging on from uncharged grains) with
# field.solver = "mesh" against the same case with field.solver = "none", in turn, REPS times.
# Each figure is ns_per_particle_step from run.json (the stepping loop; set-up and settling
# left out); the mesh runs also give their whole refreshes of the field (field_refreshes).
#
# usage: bench/field_refresh_cost.sh
# env:   REPS=2            alternating repetitions (none, mesh, none, mesh, ...)
#        DURATION=0.05     simulated seconds after settling
#        THREADS=1         tribodem threads
#        INTERVAL=         field.update_interval for the mesh runs (unset: refreshed when due)
#        TRIBODEM=build/tribodem
#        RUNDIR=runs/field_refresh_<date>
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
reps=${REPS:-2}
duration=${DURATION:-0.05}
threads=${THREADS:-1}
interval=${INTERVAL:-}
tribodem=${TRIBODEM:-build/tribodem}
rundir=${RUNDIR:-runs/field_refresh_$(date +%Y%m%d_%H%M%S)}
case=examples/pa_pc_vibrated_bed/scenario.toml
mkdir -p "$rundir"

run_case() {  # SOLVER OUT: one run; prints its ns per particle step and its refreshes
    local solver=$1 out=$2
    local extra=(--set "field.solver=\"$solver\"")
    if [[ $solver == mesh && -n $interval ]]; then extra+=(--set "field.update_interval=$interval"); fi
    "$tribodem" run "$case" --out "$out" --overwrite --quiet --threads "$threads" \
        --set "simulation.duration=$duration" "${extra[@]}"
    /usr/bin/python3 -c 'import json, sys; r = json.load(open(sys.argv[1]))
print(r["ns_per_particle_step"], r.get("field_refreshes", "-"))' "$out/run.json"
}

echo "# $case, duration $duration s after settling, $threads thread(s), mesh field.update_interval = ${interval:-unset (when due)}"
echo "# date: $(date -u '+%Y-%m-%d %H:%M:%S UTC')   commit: $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
echo "rep  none_ns  mesh_ns  mesh_refreshes  mesh/none"
for r in $(seq 1 "$reps"); do
    read -r none_ns _ < <(run_case none "$rundir/none_$r")
    read -r mesh_ns refreshes < <(run_case mesh "$rundir/mesh_$r")
    ratio=$(/usr/bin/python3 -c "print(f'{$mesh_ns / $none_ns:.3f}')")
    echo "$r  $none_ns  $mesh_ns  $refreshes  $ratio"
done
