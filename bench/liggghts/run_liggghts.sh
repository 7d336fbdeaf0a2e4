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

if [[ $# -ne 2 ]]; then
    echo "usage: $0 CSV NSTEPS" >&2
    exit 2
fi
csv=$1
nsteps=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
py=/usr/bin/python3
[[ -r $csv ]] || { echo "run_liggghts.sh: cannot read $csv" >&2; exit 1; }
[[ $nsteps =~ ^[0-9]+$ ]] || { echo "run_liggghts.sh: NSTEPS must be an integer" >&2; exit 2; }
command -v liggghts >/dev/null || { echo "run_liggghts.sh: liggghts not found (apt-get install -y liggghts)" >&2; exit 1; }

x0=${BOX_X0:-0} x1=${BOX_X1:-0.04} y0=${BOX_Y0:-0} y1=${BOX_Y1:-0.04}
z0=${BOX_Z0:--0.002} z1=${BOX_Z1:-0.15}

tmp=$(mktemp -d "${TMPDIR:-/tmp}/run_liggghts.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

"$py" "$here/csv_to_data.py" "$csv" "$tmp/bed.data" --box "$x0" "$x1" "$y0" "$y1" "$z0" "$z1" --density 1200
"$py" "$here/make_floor_stl.py" "$x0" "$x1" "$y0" "$y1" "$tmp/floor.stl"
n_in=$(grep -m1 ' atoms$' "$tmp/bed.data" | awk '{print $1}')

export OMP_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
pin=()
[[ -n ${PIN_CPU:-} ]] && pin=(taskset -c "$PIN_CPU")
# LIGGGHTS dies silently (MPI_ABORT before flushing) when stdout is a pipe or file: unbuffer it and read the log.
ranks=${RANKS:-1}
mpi=()
[[ $ranks -gt 1 ]] && mpi=(mpirun --oversubscribe -np "$ranks")
rc=0
(cd "$tmp" && stdbuf -o0 -e0 ${pin[@]+"${pin[@]}"} ${mpi[@]+"${mpi[@]}"} liggghts -in "$here/in.vib.liggghts" \
    -var data bed.data -var stl floor.stl -var nsteps "$nsteps" -log log.liggghts >screen.txt 2>&1) || rc=$?
[[ -n ${LIGGGHTS_LOG:-} ]] && cp "$tmp/log.liggghts" "$LIGGGHTS_LOG" 2>/dev/null || true

loop=$(grep -m1 '^Loop time of' "$tmp/log.liggghts" 2>/dev/null || true)
if [[ $rc -ne 0 || -z $loop ]]; then
    echo "run_liggghts.sh: liggghts failed (rc=$rc); end of its output:" >&2
    tail -n 20 "$tmp/screen.txt" >&2 || true
    exit 1
fi
# Loop time of 2.99 on 1 procs for 20000 steps with 2000 atoms
read -r loop_s procs steps n <<<"$(awk '{print $4, $6, $9, $12}' <<<"$loop")"
if [[ $n != "$n_in" ]]; then
    echo "run_liggghts.sh: WARNING: $n of $n_in atoms left at the end (atoms lost)" >&2
fi
dang=$(grep -m1 '^Dangerous builds' "$tmp/log.liggghts" | awk '{print $4}' || true)
if [[ -n $dang && $dang != 0 ]]; then
    echo "run_liggghts.sh: WARNING: $dang dangerous neighbour builds" >&2
fi
ns=$("$py" -c "import sys; print('%.4g' % (float(sys.argv[1]) * 1e9 / (int(sys.argv[2]) * int(sys.argv[3]))))" "$loop_s" "$n" "$steps")
echo "liggghts ns_per_particle_step=$ns loop_s=$loop_s n=$n steps=$steps ranks=$procs"
