#!/usr/bin/env bash
# What the granules' own field costs at default settings: the bundled PA/PC vibrated bed
# (examples/pa_pc_vibrated_bed/scenario.toml, charging on from uncharged grains) with
# field.solver = "mesh" against the same case with field.solver = "none", in turn, REPS times.
# Every run starts from the same settled bed (settled once, field "none", its particles at time
# zero read back with placement.from_csv). Each figure is ns_per_particle_step from run.json (the
# stepping loop, set-up left out), with the field's share of the mesh runs' loop (time_split_s).
#
# usage: bench/field_refresh_cost.sh
# env:   REPS=2            alternating repetitions (none, mesh, none, mesh, ...)
#        DURATION=0.05     simulated seconds after settling
#        SETTLED=csv       the settled bed to start from (default: settled here, into RUNDIR)
#        EXTRA="k=v ..."   more --set overrides for every run (no spaces in a value)
#        CHARGE_PC=        charged grains from the start: PA +CHARGE_PC, PC -CHARGE_PC pC (normal, a fifth of
#                          that spread, seed 1), written into a copy of the settled bed (its charge column)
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
settled=${SETTLED:-}
if [[ -z $settled ]]; then
    "$tribodem" run "$case" --out "$rundir/settle" --overwrite --quiet --threads "$threads" --set simulation.duration=1e-5
    settled=$rundir/settle/particles/000000.csv
fi

if [[ -n ${CHARGE_PC:-} ]]; then
    /usr/bin/python3 - "$settled" "$rundir/settled_charged.csv" "$CHARGE_PC" <<'PY'
import csv, random, sys
rng = random.Random(1)
q = float(sys.argv[3]) * 1e-12
rows = list(csv.DictReader(open(sys.argv[1])))
with open(sys.argv[2], "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    w.writeheader()
    for r in rows:
        mean = q if r["species"] == "PA" else -q
        r["charge"] = repr(rng.gauss(mean, 0.2 * q))
        w.writerow(r)
PY
    settled=$rundir/settled_charged.csv
fi

run_case() {  # SOLVER OUT: one run; prints its ns per particle step and its refreshes
    local solver=$1 out=$2
    local extra=(--set "field.solver=\"$solver\"")
    for kv in ${EXTRA:-}; do extra+=(--set "$kv"); done
    if [[ $solver == mesh && -n $interval ]]; then extra+=(--set "field.update_interval=$interval"); fi
    "$tribodem" run "$case" --out "$out" --overwrite --quiet --threads "$threads" \
        --set "simulation.duration=$duration" --set "placement.from_csv=\"$settled\"" --set placement.settle=0 \
        "${extra[@]}"
    /usr/bin/python3 -c 'import json, sys; r = json.load(open(sys.argv[1]))
print(r["ns_per_particle_step"], "%.3f" % (r["time_split_s"]["field"] / r["wall_time_s"]))' "$out/run.json"
}

echo "# $case ${EXTRA:-}${CHARGE_PC:+ grains charged +-$CHARGE_PC pC}, duration $duration s after settling, $threads thread(s), mesh field.update_interval = ${interval:-unset (when due)}"
echo "# date: $(date -u '+%Y-%m-%d %H:%M:%S UTC')   commit: $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
echo "rep  none_ns  mesh_ns  mesh_field_share  mesh/none"
for r in $(seq 1 "$reps"); do
    read -r none_ns _ < <(run_case none "$rundir/none_$r")
    read -r mesh_ns share < <(run_case mesh "$rundir/mesh_$r")
    ratio=$(/usr/bin/python3 -c "print(f'{$mesh_ns / $none_ns:.3f}')")
    echo "$r  $none_ns  $mesh_ns  $share  $ratio"
done
