#!/usr/bin/env bash
# What empty space costs: a dilute run against the dense bed of the same count, per particle-step.
# Dilute: N grains of 3 mm falling at 1-3 m/s through a box 0.4 x 0.1 x 1 m tall, periodic in y, top
# open (bench/dilute.toml, the cloud made by bench/dilute_bed.py). Dense: the benchmark bed of
# bench/bed at the same N (10 layers on a floor periodic in x and y, 0.08 m deep, x scaled with N),
# settled once, then shaken at Gamma = 10 (bench/bed/vibrate.toml). Both use the same material
# (PA-like), step, skin and outputs (off), no charging and no field. Runs alternate, REPS of each,
# STEPS steps each; each figure is ns_per_particle_step from run.json (the stepping loop, start-up
# and settling left out), with the run's neighbour builds and the rebuild's share of its loop.
# Prints the ratio dilute / dense of each pair and the median ratio.
#
# usage: bench/dilute.sh
# env:   REPS=2            alternating pairs (dilute, dense, dense, dilute, ...)
#        STEPS=20000       steps per run (one period of the dense bed's vibration at 1 us)
#        N=10000           grains in each
#        HEIGHT=1          the dilute box's height (m), its cloud from 0.25 to 0.99 of it (10: ten times sparser)
#        THREADS=1         tribodem threads
#        SETTLED=csv       the settled dense bed to start from (default: settled here, into RUNDIR)
#        TRIBODEM=build/tribodem
#        RUNDIR=runs/dilute_<date>
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
reps=${REPS:-2}
steps=${STEPS:-20000}
n=${N:-10000}
height=${HEIGHT:-1}
threads=${THREADS:-1}
tribodem=${TRIBODEM:-build/tribodem}
rundir=${RUNDIR:-runs/dilute_$(date +%Y%m%d_%H%M%S)}
py=/usr/bin/python3
mkdir -p "$rundir"

# the dense bed: the 20000 bed's box (0.2 x 0.08 m) cut to N, in PA
box=$($py -c "print(f'[{0.2 * $n / 20000!r},0.08,0.15]')")
pa=(--set 'material.0.density="1140 kg/m^3"' --set 'material.0.youngs_modulus="2.7 GPa"'
    --set material.0.poisson_ratio=0.39)
settled=${SETTLED:-}
if [[ -z $settled ]]; then
    echo "== settling the dense bed of $n" >&2
    "$tribodem" run bench/bed/scenario.toml --out "$rundir/settle" --overwrite --quiet --threads "$threads" \
        --set "species.0.count=$n" --set "container.size=$box" "${pa[@]}"
    settled=$rundir/settle/particles/000000.csv
fi
cloud=$rundir/cloud.csv
read -r zlo zhi < <($py -c "print(0.25 * $height, 0.99 * $height)")
$py bench/dilute_bed.py "$cloud" "$n" 0.4 0.1 "$zlo" "$zhi" 0.0015 0.0005 1

run_case() {  # dilute|dense OUT: one run; prints its ns per particle-step, builds and rebuild share
    local out=$2
    if [[ $1 == dilute ]]; then
        "$tribodem" run bench/dilute.toml --out "$out" --overwrite --quiet --threads "$threads" \
            --set "placement.from_csv=\"$cloud\"" --set "container.size=[0.4,0.1,$height]" --set "simulation.steps=$steps"
    else
        "$tribodem" run bench/bed/vibrate.toml --out "$out" --overwrite --quiet --threads "$threads" \
            --set "placement.from_csv=\"$settled\"" --set "container.size=$box" --set "simulation.steps=$steps" \
            --set output.checkpoint_every=0 "${pa[@]}"
    fi
    $py -c 'import json, sys; r = json.load(open(sys.argv[1]))
print(r["ns_per_particle_step"], r["neighbor_builds"], "%.3f" % (r["time_split_s"]["rebuild"] / r["wall_time_s"]))' "$out/run.json"
}

echo "# N = $n, dilute box 0.4 x 0.1 x $height m, $steps steps of 1 us, $threads thread(s); dense bed: $settled"
echo "# date: $(date -u '+%Y-%m-%d %H:%M:%S UTC')   commit: $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
echo "rep  dilute_ns  builds  rebuild_share  dense_ns  builds  rebuild_share  dilute/dense"
ratios=()
for r in $(seq 1 "$reps"); do
    if ((r % 2)); then
        read -r d_ns d_b d_s < <(run_case dilute "$rundir/dilute_$r")
        read -r b_ns b_b b_s < <(run_case dense "$rundir/dense_$r")
    else
        read -r b_ns b_b b_s < <(run_case dense "$rundir/dense_$r")
        read -r d_ns d_b d_s < <(run_case dilute "$rundir/dilute_$r")
    fi
    ratio=$($py -c "print(f'{$d_ns / $b_ns:.3f}')")
    ratios+=("$ratio")
    echo "$r  $d_ns  $d_b  $d_s  $b_ns  $b_b  $b_s  $ratio"
done
printf "median dilute/dense %s\n" "$(printf '%s\n' "${ratios[@]}" | sort -g |
    awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')"
