#!/usr/bin/env bash
# Strong scaling on this machine: the vibrated bed of bench/bed at N = 20000 and
# 200000 (the 20000 bed tiled 2 x 5), on 1 rank x 1 thread, 2 ranks x 1 thread
# and 1 rank x 2 threads; then the charged PA/PC bed with the mesh field on 1 and
# 2 ranks. Prints ns per particle-step, the speed-up over 1 x 1, and where the
# time went (run.json's time_split_s), and writes results.csv for
# bench/scaling/model.py.
#
# Ranks are not bound to cores (--bind-to none): OpenMPI binds each rank to one
# core by default, which would put all of a rank's threads on it.
#
# The host's core-to-core round trip (bench_micro's BM_CoreToCoreRoundTrip, when built) is printed
# before and after the runs: on a shared host it moves, and the two-thread gain with it.
#
# usage: bench/scaling/run_scaling.sh            env: REPS=2 STEPS=2000 RUNDIR=dir TRIBODEM=path
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
py=/usr/bin/python3
reps=${REPS:-2}
steps=${STEPS:-2000}
tribodem=${TRIBODEM:-build/tribodem}
rundir=${RUNDIR:-runs/scaling_$(date +%Y%m%d_%H%M%S)}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
export OMPI_MCA_btl_vader_single_copy_mechanism=none OMP_WAIT_POLICY=PASSIVE
mkdir -p "$rundir"
results=$rundir/results.csv
micro=$(dirname "$tribodem")/bench/bench_micro
round_trip() {  # prints the core-to-core round trip in ns, or "-" without bench_micro
    [[ -x $micro ]] || { echo "-"; return; }
    "$micro" --benchmark_filter=CoreToCoreRoundTrip --benchmark_format=csv 2>/dev/null |
        "$py" -c "import csv, sys; r = list(csv.DictReader(l for l in sys.stdin if not l.startswith('Run'))); print('%.0f' % float(r[0]['ns_per_item']) if r and r[0].get('ns_per_item') else '-')"
}
trip_before=$(round_trip)
echo "case,n,ranks,threads,rep,ns_per_particle_step,wall_s,exchange_s,rebuild_s,field_s,ghosts,imbalance" >"$results"

bed20k=$rundir/bed_20000/particles/000000.csv
if [[ ! -s $bed20k ]]; then
    echo "== settling the 20000 bed" >&2
    "$tribodem" run bench/bed/scenario.toml --out "$rundir/bed_20000" --quiet --overwrite \
        --set "species.0.count=20000" --set "container.size=[0.2,0.08,0.15]"
fi
bed200k=$rundir/bed_200000.csv
"$py" bench/bed/tile.py "$bed20k" "$bed200k" 2 5

record() {  # case n ranks threads rep run.json
    "$py" - "$@" >>"$results" <<'PY'
import json, sys
case, n, ranks, threads, rep, path = sys.argv[1:7]
j = json.load(open(path))
t = j.get("time_split_s", {})
print(f"{case},{n},{ranks},{threads},{rep},{j['ns_per_particle_step']},{j['wall_time_s']},{t.get('exchange', 0)},"
      f"{t.get('rebuild', 0)},{t.get('field', 0)},{j.get('ghosts', 0)},{j.get('load_imbalance', 1)}")
PY
}

for n in 20000 200000; do
    if [[ $n == 20000 ]]; then bed=$bed20k size="[0.2,0.08,0.15]" s=$steps; else bed=$bed200k size="[0.4,0.4,0.15]" s=$((steps / 4)); fi
    for ((r = 1; r <= reps; r++)); do
        for cfg in "1 1" "2 1" "1 2"; do
            read -r ranks threads <<<"$cfg"
            out=$rundir/bed_${n}_${ranks}x${threads}_$r
            rm -rf "$out"
            mpirun --bind-to none -np "$ranks" "$tribodem" run bench/bed/vibrate.toml --out "$out" --quiet --threads "$threads" \
                --set "placement.from_csv=$bed" --set "container.size=$size" --set "simulation.steps=$s"
            record bed "$n" "$ranks" "$threads" "$r" "$out/run.json"
            echo "   bed N=$n ${ranks}x${threads} rep $r: $(tail -1 "$results")" >&2
        done
    done
done

# charged: the PA/PC case (3026 granules), charging on, mesh field refreshed every 20 steps
for ((r = 1; r <= reps; r++)); do
    for cfg in "1 1" "2 1"; do
        read -r ranks threads <<<"$cfg"
        out=$rundir/charged_${ranks}x${threads}_$r
        rm -rf "$out"
        mpirun --bind-to none -np "$ranks" "$tribodem" run examples/pa_pc_vibrated_bed/scenario.toml --out "$out" --quiet \
            --threads "$threads" --set 'field.solver="mesh"' --set field.update_interval=20 \
            --set simulation.duration=0.003 --set placement.settle=0.002 --set output.series_every=0.0 \
            --set output.snapshot_every=0.0 --set output.particles_csv_every=0.0
        record charged 3026 "$ranks" "$threads" "$r" "$out/run.json"
        echo "   charged ${ranks}x${threads} rep $r: $(tail -1 "$results")" >&2
    done
done

{
    echo "# strong scaling, $(date -u '+%Y-%m-%d %H:%M UTC'), $(hostname), $(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -1), $(nproc) cores"
    echo "# core-to-core round trip: $trip_before ns before the runs, $(round_trip) ns after"
    "$py" bench/scaling/model.py "$results" --table
} | tee "$rundir/table.txt"
