# Shared by bench/liggghts/run_liggghts.sh and bench/lammps/run_lammps.sh (sourced, not run):
# the arguments and environment of a peer run, and the reading of its "Loop time" line.

# peer_setup NAME EXECUTABLE PACKAGE "$@": checks CSV NSTEPS and the executable; sets csv, nsteps, py,
# x0 x1 y0 y1 z0 z1 (BOX_* or the defaults), tmp (removed on exit), pin and mpi (command prefixes).
peer_setup() {
    local name=$1 exe=$2 package=$3
    shift 3
    if [[ $# -ne 2 ]]; then
        echo "usage: $name CSV NSTEPS" >&2
        exit 2
    fi
    csv=$1
    nsteps=$2
    py=/usr/bin/python3
    [[ -r $csv ]] || { echo "$name: cannot read $csv" >&2; exit 1; }
    [[ $nsteps =~ ^[0-9]+$ ]] || { echo "$name: NSTEPS must be an integer" >&2; exit 2; }
    command -v "$exe" >/dev/null || { echo "$name: $exe not found (apt-get install -y $package)" >&2; exit 1; }
    x0=${BOX_X0:-0} x1=${BOX_X1:-0.04} y0=${BOX_Y0:-0} y1=${BOX_Y1:-0.04}
    z0=${BOX_Z0:--0.002} z1=${BOX_Z1:-0.15}
    tmp=$(mktemp -d "${TMPDIR:-/tmp}/${name%.sh}.XXXXXX")
    trap 'rm -rf "$tmp"' EXIT
    export OMP_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    pin=()
    [[ -n ${PIN_CPU:-} ]] && pin=(taskset -c "$PIN_CPU")
    local ranks=${RANKS:-1}
    mpi=()
    [[ $ranks -gt 1 ]] && mpi=(mpirun --oversubscribe -np "$ranks")
    return 0
}

# peer_report NAME LABEL LOG RC N_IN: from "Loop time of X on P procs for S steps with N atoms" in LOG,
# prints "LABEL ns_per_particle_step=... loop_s=... n=... steps=... ranks=..."; warns on lost atoms and
# dangerous neighbour builds; fails (with the end of $tmp/screen.txt) when the run did.
peer_report() {
    local name=$1 label=$2 log=$3 rc=$4 n_in=$5
    local loop loop_s procs steps n dang ns
    loop=$(grep -m1 '^Loop time of' "$log" 2>/dev/null || true)
    if [[ $rc -ne 0 || -z $loop ]]; then
        echo "$name: the run failed (rc=$rc); end of its output:" >&2
        tail -n 20 "$tmp/screen.txt" >&2 || true
        exit 1
    fi
    read -r loop_s procs steps n <<<"$(awk '{print $4, $6, $9, $12}' <<<"$loop")"
    if [[ $n != "$n_in" ]]; then
        echo "$name: WARNING: $n of $n_in atoms left at the end (atoms lost)" >&2
    fi
    if grep -q 'WARNING: Lost atoms' "$log"; then
        echo "$name: WARNING: $(grep -m1 'WARNING: Lost atoms' "$log")" >&2
    fi
    dang=$(grep -m1 '^Dangerous builds' "$log" | awk '{print $4}' || true)
    if [[ -n $dang && $dang != 0 ]]; then
        echo "$name: WARNING: $dang dangerous neighbour builds" >&2
    fi
    ns=$("$py" -c "import sys; print('%.4g' % (float(sys.argv[1]) * 1e9 / (int(sys.argv[2]) * int(sys.argv[3]))))" \
        "$loop_s" "$n" "$steps")
    echo "$label ns_per_particle_step=$ns loop_s=$loop_s n=$n steps=$steps ranks=$procs"
}
