#!/usr/bin/env bash
# Run the LAMMPS benchmark bed (in.vib.lammps, or in.vib_coul.lammps with COUL=1) on a tribodem particle CSV and print
#   lammps ns_per_particle_step=<v> loop_s=<v> n=<N> steps=<S> ranks=<P>        (COUL=1: lammps_coul ...)
# from LAMMPS' "Loop time of X on P procs for S steps with N atoms" line: ns = X / (N * S) * 1e9.
#
# usage: bench/lammps/run_lammps.sh CSV NSTEPS
# env:   BOX_X0 BOX_X1 BOX_Y0 BOX_Y1  periodic x/y box in m (default 0 0.04 0 0.04)
#        BOX_Z0 BOX_Z1                 z extent in m (default -0.002 0.15; the floor moves between 0 and 2 mm)
#        COUL=1                        charged bed: every sphere carries the CSV's charge column, + coul/cut 15 mm
#        LAMMPS_LOG=path               keep a copy of the LAMMPS log there
#        PIN_CPU=k                     run under taskset -c k
#        RANKS=n                       MPI ranks (default 1: no mpirun)
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/../peer_common.sh"
peer_setup run_lammps.sh lmp lammps "$@"

coul=${COUL:-0}
if [[ $coul == 1 ]]; then
    input=$here/in.vib_coul.lammps label=lammps_coul conv=(--charges)
else
    input=$here/in.vib.lammps label=lammps conv=()
fi

"$py" "$here/../liggghts/csv_to_data.py" "$csv" "$tmp/bed.data" --box "$x0" "$x1" "$y0" "$y1" "$z0" "$z1" \
    --density 1200 --format lammps ${conv[@]+"${conv[@]}"}
n_in=$(grep -m1 ' atoms$' "$tmp/bed.data" | awk '{print $1}')

rc=0
(cd "$tmp" && ${pin[@]+"${pin[@]}"} ${mpi[@]+"${mpi[@]}"} lmp -nocite -in "$input" \
    -var data bed.data -var nsteps "$nsteps" -log log.lammps >screen.txt 2>&1) || rc=$?
[[ -n ${LAMMPS_LOG:-} ]] && cp "$tmp/log.lammps" "$LAMMPS_LOG" 2>/dev/null || true

peer_report run_lammps.sh "$label" "$tmp/log.lammps" "$rc" "$n_in"
