#!/usr/bin/env bash
# Run the LIGGGHTS benchmark bed (in.vib.liggghts) on a tribodem particle CSV, single rank, and print
#   liggghts ns_per_particle_step=<v> loop_s=<v> n=<N> steps=<S>
# from LIGGGHTS' "Loop time of X on 1 procs for S steps with N atoms" line.
#
# usage: bench/liggghts/run_liggghts.sh CSV NSTEPS
# env:   BOX_X0 BOX_X1 BOX_Y0 BOX_Y1  periodic x/y box in m (default 0 0.04 0 0.04)
#        BOX_Z0 BOX_Z1                 z extent in m (default -0.002 0.15; the floor moves between 0 and 2 mm)
#        LIGGGHTS_LOG=path             keep a copy of the LIGGGHTS log there
#        PIN_CPU=k                     run under taskset -c k
#        RANKS=n                       MPI ranks (default 1: no mpirun)
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/../peer_common.sh"
peer_setup run_liggghts.sh liggghts liggghts "$@"

"$py" "$here/csv_to_data.py" "$csv" "$tmp/bed.data" --box "$x0" "$x1" "$y0" "$y1" "$z0" "$z1" --density 1200
"$py" "$here/make_floor_stl.py" "$x0" "$x1" "$y0" "$y1" "$tmp/floor.stl"
n_in=$(grep -m1 ' atoms$' "$tmp/bed.data" | awk '{print $1}')

# LIGGGHTS dies silently (MPI_ABORT before flushing) when stdout is a pipe or file: unbuffer it and read the log.
rc=0
(cd "$tmp" && stdbuf -o0 -e0 ${pin[@]+"${pin[@]}"} ${mpi[@]+"${mpi[@]}"} liggghts -in "$here/in.vib.liggghts" \
    -var data bed.data -var stl floor.stl -var nsteps "$nsteps" -log log.liggghts >screen.txt 2>&1) || rc=$?
[[ -n ${LIGGGHTS_LOG:-} ]] && cp "$tmp/log.liggghts" "$LIGGGHTS_LOG" 2>/dev/null || true

peer_report run_liggghts.sh liggghts "$tmp/log.liggghts" "$rc" "$n_in"
