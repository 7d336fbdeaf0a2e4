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

if [[ $# -ne 2 ]]; then
    echo "usage: $0 CSV NSTEPS" >&2
    exit 2
fi
csv=$1
nsteps=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
py=/usr/bin/python3
[[ -r $csv ]] || { echo "run_lammps.sh: cannot read $csv" >&2; exit 1; }
[[ $nsteps =~ ^[0-9]+$ ]] || { echo "run_lammps.sh: NSTEPS must be an integer" >&2; exit 2; }
command -v lmp >/dev/null || { echo "run_lammps.sh: lmp not found (apt-get install -y lammps)" >&2; exit 1; }

x0=${BOX_X0:-0} x1=${BOX_X1:-0.04} y0=${BOX_Y0:-0} y1=${BOX_Y1:-0.04}
z0=${BOX_Z0:--0.002} z1=${BOX_Z1:-0.15}
coul=${COUL:-0}
if [[ $coul == 1 ]]; then
    input=$here/in.vib_coul.lammps label=lammps_coul conv=(--charges)
else
    input=$here/in.vib.lammps label=lammps conv=()
fi

tmp=$(mktemp -d "${TMPDIR:-/tmp}/run_lammps.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

"$py" "$here/../liggghts/csv_to_data.py" "$csv" "$tmp/bed.data" --box "$x0" "$x1" "$y0" "$y1" "$z0" "$z1" \
    --density 1200 --format lammps ${conv[@]+"${conv[@]}"}
n_in=$(grep -m1 ' atoms$' "$tmp/bed.data" | awk '{print $1}')

export OMP_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
pin=()
[[ -n ${PIN_CPU:-} ]] && pin=(taskset -c "$PIN_CPU")
ranks=${RANKS:-1}
mpi=()
[[ $ranks -gt 1 ]] && mpi=(mpirun --oversubscribe -np "$ranks")
rc=0
(cd "$tmp" && ${pin[@]+"${pin[@]}"} ${mpi[@]+"${mpi[@]}"} lmp -nocite -in "$input" \
    -var data bed.data -var nsteps "$nsteps" -log log.lammps >screen.txt 2>&1) || rc=$?
[[ -n ${LAMMPS_LOG:-} ]] && cp "$tmp/log.lammps" "$LAMMPS_LOG" 2>/dev/null || true

loop=$(grep -m1 '^Loop time of' "$tmp/log.lammps" 2>/dev/null || true)
if [[ $rc -ne 0 || -z $loop ]]; then
    echo "run_lammps.sh: lmp failed (rc=$rc); end of its output:" >&2
    tail -n 20 "$tmp/screen.txt" >&2 || true
    exit 1
fi
# Loop time of 2.79 on 1 procs for 20000 steps with 2000 atoms
read -r loop_s procs steps n <<<"$(awk '{print $4, $6, $9, $12}' <<<"$loop")"
if [[ $n != "$n_in" ]]; then
    echo "run_lammps.sh: WARNING: $n of $n_in atoms left at the end (atoms lost)" >&2
fi
if grep -q 'WARNING: Lost atoms' "$tmp/log.lammps"; then
    echo "run_lammps.sh: WARNING: $(grep -m1 'WARNING: Lost atoms' "$tmp/log.lammps")" >&2
fi
dang=$(grep -m1 '^Dangerous builds' "$tmp/log.lammps" | awk '{print $4}' || true)
if [[ -n $dang && $dang != 0 ]]; then
    echo "run_lammps.sh: WARNING: $dang dangerous neighbour builds" >&2
fi
ns=$("$py" -c "import sys; print('%.4g' % (float(sys.argv[1]) * 1e9 / (int(sys.argv[2]) * int(sys.argv[3]))))" "$loop_s" "$n" "$steps")
echo "$label ns_per_particle_step=$ns loop_s=$loop_s n=$n steps=$steps ranks=$procs"
