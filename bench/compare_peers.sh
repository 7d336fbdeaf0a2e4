#!/usr/bin/env bash
# Side-by-side speed benchmark: tribodem vs LIGGGHTS 3.8 and LAMMPS (29 Sep 2021) on the same settled vibrated bed,
# tribodem on THREADS OpenMP threads against each peer on as many MPI ranks; optionally (CHARGED=1) also the charged
# bed: tribodem with every sphere charged, the mesh field and charging on, against LAMMPS granular + coul/cut 15 mm.
#
# usage: bench/compare_peers.sh [N ...]        (default N = 2000 20000; 200000 only if asked)
# env:   REPS=3          repetitions; each runs tribodem, then each peer, then (CHARGED=1) tribodem charged and
#                        LAMMPS coul/cut, so every code alternates with the others: A B C A B C ...
#        STEPS=20000     timed steps per run (dt = 1e-6 s; 20000 = one vibration period)
#        PEERS="liggghts lammps"  peers of the uncharged bed (either or both, or none; default both)
#        CHARGING=0      1: also tribodem with charging on (field none) on the uncharged bed, against each peer
#        CHARGED=0       1: also the charged pair (tribodem charged vs LAMMPS coul/cut, whatever PEERS says),
#                        and tribodem charged against tribodem uncharged
#        COUL=1          0: the charged pair without LAMMPS coul/cut (tribodem charged against its uncharged
#                        self only: coul/cut takes 25 times as long, too long for whole periods)
#        SEGMENTS=1     k > 1: each tribodem run of a repetition is done in k pieces of STEPS/k steps (stopped
#                        with --checkpoint-at-step, resumed, bit for bit the same run), and the repetition's
#                        tribodem runs take turns piece by piece (uncharged, [charging,] charged, then again),
#                        before the peers: runs of a minute each, in turn, see different phases of a host
#                        whose speed drifts by a third within minutes, while pieces of 10-20 s see nearly the
#                        same. A run's ns are its pieces' loop times summed (set-up not counted, as for one run).
#        FIELD_INTERVAL=100  tribodem charged: field.update_interval (steps between refreshes of the mesh field);
#                        "due": left unset, refreshed when due (the displacement and charge criterion)
#        Q_MEAN_PC=-5 Q_STD_PC=10  charged bed: every sphere gets a charge drawn from a normal distribution (pC,
#                        seed 1), written into the bed CSV that both codes read, so both carry the very same charges
#        RUNDIR=dir      output folder (default runs/compare_peers_<date>); an existing bed_N is reused
#        TRIBODEM=path   tribodem executable (default build/tribodem)
#        PIN_CPU=k       pin every timed run (all codes) to CPU k with taskset
#        THREADS=1       tribodem threads = LIGGGHTS / LAMMPS MPI ranks
# Box per N (periodic x,y, min corner at 0,0; z to 0.15 m): 2000: 40x40 mm, 20000: 200x80 mm, 200000: 400x400 mm.
# Charged tribodem = bench/bed/vibrate.toml with --set field.solver=mesh container.electrical=grounded (the floor is
# the only face: periodic x,y, open top) charging.enabled=true [field.update_interval=FIELD_INTERVAL], reading the
# charged copy of the bed (bed_N_charged.csv; the CSV's charge column wins over species.initial_charge).
# LAMMPS: bench/lammps/in.vib.lammps and in.vib_coul.lammps (restitution argument 0.7292 = measured 0.8 with its
# tsuji damping); coul/cut is a plain pair sum without the floor's images, tribodem's mesh field has them.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
py=/usr/bin/python3
reps=${REPS:-3}
threads=${THREADS:-1}
steps=${STEPS:-20000}
tribodem=${TRIBODEM:-build/tribodem}
rundir=${RUNDIR:-runs/compare_peers_$(date +%Y%m%d_%H%M%S)}
peers=${PEERS:-liggghts lammps}
charged=${CHARGED:-0}
charging=${CHARGING:-0}
coul=${COUL:-1}
field_interval=${FIELD_INTERVAL:-100}
segments=${SEGMENTS:-1}
q_mean=${Q_MEAN_PC:--5}
q_std=${Q_STD_PC:-10}
sizes=("$@")
[[ ${#sizes[@]} -gt 0 ]] || sizes=(2000 20000)

want_liggghts=0 want_lammps=0
for p in $peers; do
    case $p in
        liggghts) want_liggghts=1 ;;
        lammps) want_lammps=1 ;;
        none) ;;
        *) echo "compare_peers.sh: unknown peer '$p' in PEERS (liggghts, lammps, none)" >&2; exit 2 ;;
    esac
done
[[ $charged == 0 || $charged == 1 ]] || { echo "compare_peers.sh: CHARGED must be 0 or 1" >&2; exit 2; }
[[ $charging == 0 || $charging == 1 ]] || { echo "compare_peers.sh: CHARGING must be 0 or 1" >&2; exit 2; }
[[ $coul == 0 || $coul == 1 ]] || { echo "compare_peers.sh: COUL must be 0 or 1" >&2; exit 2; }
[[ $segments =~ ^[1-9][0-9]*$ ]] || { echo "compare_peers.sh: SEGMENTS must be a positive integer" >&2; exit 2; }
[[ $field_interval =~ ^[1-9][0-9]*$ ]] || { echo "compare_peers.sh: FIELD_INTERVAL must be a positive integer" >&2; exit 2; }

[[ -x $tribodem ]] || { echo "compare_peers.sh: $tribodem not found or not executable (build it first)" >&2; exit 1; }
[[ -x $py ]] || { echo "compare_peers.sh: $py missing" >&2; exit 1; }
install_pkg() {  # command package
    if ! command -v "$1" >/dev/null; then
        echo "compare_peers.sh: installing $2" >&2
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$2" >/dev/null
    fi
}
[[ $want_liggghts == 1 ]] && install_pkg liggghts liggghts
[[ $want_lammps == 1 || ($charged == 1 && $coul == 1) ]] && install_pkg lmp lammps
mkdir -p "$rundir"
results=$rundir/results.csv
echo "n,rep,code,ns_per_particle_step,loop_s" >"$results"
pin=()
[[ -n ${PIN_CPU:-} ]] && pin=(taskset -c "$PIN_CPU")

box_for() {  # N -> "LX LY" in metres
    case $1 in
        2000) echo "0.04 0.04" ;;
        20000) echo "0.2 0.08" ;;
        200000) echo "0.4 0.4" ;;
        *) echo "compare_peers.sh: no box defined for N=$1 (use 2000, 20000 or 200000)" >&2; return 1 ;;
    esac
}

json_field() {  # KEY run.json [ADD]: the number under KEY in run.json (plus ADD)
    "$py" - "$@" <<'PY'
import re, sys
m = re.search(r'"%s"\s*:\s*([-+0-9.eE]+)' % sys.argv[1], open(sys.argv[2]).read())
if not m:
    sys.exit("compare_peers.sh: no %s in %s" % (sys.argv[1], sys.argv[2]))
print("%.9g" % (float(m.group(1)) + float(sys.argv[3] if len(sys.argv) > 3 else 0)))
PY
}

charge_csv() {  # IN.csv OUT.csv MEAN_pC STD_pC: the bed with a seeded normal charge on every sphere
    "$py" - "$@" <<'PY'
import csv, random, sys
src, dst, mean, std = sys.argv[1], sys.argv[2], float(sys.argv[3]) * 1e-12, float(sys.argv[4]) * 1e-12
rng = random.Random(1)
with open(src, newline="") as f:
    rd = csv.reader(f)
    head = next(rd)
    rows = list(rd)
if "charge" not in head:
    head.append("charge")
    rows = [r + ["0"] for r in rows]
k = head.index("charge")
for r in rows:
    r[k] = "%.9g" % rng.gauss(mean, std)
with open(dst, "w", newline="") as f:
    w = csv.writer(f, lineterminator="\n")
    w.writerow(head)
    w.writerows(rows)
PY
}

ours_setup() {  # CODE: the bed (ours_csv) and the settings (ours_extra) of that tribodem run
    case $1 in
        tribodem) ours_csv=$bed ours_extra=() ;;
        tribodem_charging) ours_csv=$bed ours_extra=(--set charging.enabled=true) ;;
        tribodem_charged)
            ours_csv=$qbed
            ours_extra=(--set field.solver=mesh --set container.electrical=grounded --set charging.enabled=true)
            if [[ $field_interval != due ]]; then ours_extra+=(--set "field.update_interval=$field_interval"); fi ;;
    esac
}

ours_start() {  # CODE [run options...]: a tribodem run of CODE's bed into its folder (ours_out)
    local code=$1
    shift
    ours_setup "$code"
    ours_out=$rundir/${code/tribodem/ours}_${n}_$r
    rm -rf "$ours_out"
    ${pin[@]+"${pin[@]}"} "$tribodem" run bench/bed/vibrate.toml --out "$ours_out" --quiet --threads "$threads" \
        --set "placement.from_csv=$ours_csv" --set "container.size=$size" --set "simulation.steps=$steps" \
        ${ours_extra[@]+"${ours_extra[@]}"} "$@"
}

ours_result() {  # CODE NS: append a tribodem run's ns to the results
    echo "$n,$r,$1,$2," >>"$results"
    echo "   N=$n rep $r $1 ns_per_particle_step=$2" >&2
}

ours_run() {  # CODE: one tribodem run in one go
    ours_start "$1"
    ours_result "$1" "$(json_field ns_per_particle_step "$ours_out/run.json")"
}

ours_pieces() {  # CODE ...: those tribodem runs in SEGMENTS pieces each, taking turns piece by piece
    local k code stop
    local -A loop=()
    for ((k = 1; k <= segments; k++)); do
        stop=$((steps * k / segments))
        for code in "$@"; do
            local -a until=()
            ((k < segments)) && until=(--checkpoint-at-step "$stop")
            if ((k == 1)); then
                ours_start "$code" ${until[@]+"${until[@]}"}
            else
                ours_out=$rundir/${code/tribodem/ours}_${n}_$r
                ${pin[@]+"${pin[@]}"} "$tribodem" resume "$ours_out" --quiet --threads "$threads" ${until[@]+"${until[@]}"}
            fi
            loop[$code]=$(json_field wall_time_s "$ours_out/run.json" "${loop[$code]:-0}")
        done
    done
    for code in "$@"; do
        ours_result "$code" "$(awk -v s="${loop[$code]}" -v n="$n" -v k="$steps" 'BEGIN { printf "%.6g", s * 1e9 / (n * k) }')"
    done
}

peer_run() {  # CODE LINE: append the ns and loop time of a run_*.sh output LINE to the results
    local ns loop
    ns=$(sed -n 's/.*ns_per_particle_step=\([^ ]*\).*/\1/p' <<<"$2")
    loop=$(sed -n 's/.*loop_s=\([^ ]*\).*/\1/p' <<<"$2")
    echo "$n,$r,$1,$ns,$loop" >>"$results"
    echo "   N=$n rep $r $2" >&2
}

for n in "${sizes[@]}"; do
    read -r lx ly <<<"$(box_for "$n")"
    size="[$lx,$ly,0.15]"
    bed=$rundir/bed_$n/particles/000000.csv
    if [[ ! -s $bed ]]; then
        echo "== N=$n: settling the bed ($size)" >&2
        rm -rf "$rundir/bed_$n"
        "$tribodem" run bench/bed/scenario.toml --out "$rundir/bed_$n" --quiet \
            --set "species.0.count=$n" --set "container.size=$size"
        [[ -s $bed ]] || { echo "compare_peers.sh: tribodem wrote no $bed" >&2; exit 1; }
    else
        echo "== N=$n: reusing $bed" >&2
    fi
    qbed=$rundir/bed_${n}_charged.csv
    if [[ $charged == 1 ]]; then
        charge_csv "$bed" "$qbed" "$q_mean" "$q_std"
        echo "== N=$n: charged bed $qbed (q ~ N($q_mean pC, $q_std pC), seed 1)" >&2
    fi
    box=(BOX_X0=0 BOX_X1="$lx" BOX_Y0=0 BOX_Y1="$ly")
    for ((r = 1; r <= reps; r++)); do
        ours_codes=(tribodem)
        [[ $charging == 1 ]] && ours_codes+=(tribodem_charging)
        [[ $charged == 1 ]] && ours_codes+=(tribodem_charged)
        if ((segments > 1)); then
            ours_pieces "${ours_codes[@]}"
        else
            ours_run tribodem
            [[ $charging == 1 ]] && ours_run tribodem_charging
        fi

        if [[ $want_liggghts == 1 ]]; then
            line=$(env RANKS="$threads" "${box[@]}" LIGGGHTS_LOG="$rundir/liggghts_${n}_$r.log" \
                bench/liggghts/run_liggghts.sh "$bed" "$steps")
            peer_run liggghts "$line"
        fi
        if [[ $want_lammps == 1 ]]; then
            line=$(env RANKS="$threads" "${box[@]}" COUL=0 LAMMPS_LOG="$rundir/lammps_${n}_$r.log" \
                bench/lammps/run_lammps.sh "$bed" "$steps")
            peer_run lammps "$line"
        fi
        if [[ $charged == 1 ]]; then
            ((segments > 1)) || ours_run tribodem_charged
            if [[ $coul == 1 ]]; then
                line=$(env RANKS="$threads" "${box[@]}" COUL=1 LAMMPS_LOG="$rundir/lammps_coul_${n}_$r.log" \
                    bench/lammps/run_lammps.sh "$qbed" "$steps")
                peer_run lammps_coul "$line"
            fi
        fi
    done
done

names=()
[[ $want_liggghts == 1 ]] && names+=("LIGGGHTS 3.8")
[[ $want_lammps == 1 ]] && names+=("LAMMPS 29 Sep 2021 pair granular")
peers_text=$(IFS=,; echo "${names[*]:-no peer}" | sed 's/,/, /g')
{
    echo "# tribodem ($threads threads) vs $peers_text ($threads MPI ranks), $steps steps, dt = 1e-6 s, $reps alternating repetitions"
    [[ $charged == 1 ]] && echo "# charged: every sphere q ~ normal($q_mean pC, $q_std pC), seed 1, the same in both codes;" \
        "tribodem field.solver = mesh, field.update_interval = $field_interval, floor grounded, charging on" \
        "$([[ $coul == 1 ]] && echo "; LAMMPS granular + coul/cut 15 mm (charges fixed)")"
    [[ $charging == 1 ]] && echo "# charging: tribodem with charging.enabled = true on the uncharged bed (field none)"
    echo "# date: $(date -u '+%Y-%m-%d %H:%M:%S UTC')   host: $(hostname)   cpu: $(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -1)${PIN_CPU:+   pinned to CPU $PIN_CPU}"
    "$py" - "$results" <<'PY'
import csv, statistics as st, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ns = sorted({int(r["n"]) for r in rows})
# (ours code, peer code, ours header, peer header, ratio header); the LIGGGHTS block is the table as it always was
pairs = [("tribodem", "liggghts", "tribodem ns/(particle step)", "LIGGGHTS ns/(particle step)", "ours/L"),
         ("tribodem", "lammps", "tribodem ns/(particle step)", "LAMMPS ns/(particle step)", "ours/M"),
         ("tribodem_charging", "liggghts", "tribodem charging ns/(p step)", "LIGGGHTS ns/(particle step)", "ours/L"),
         ("tribodem_charging", "lammps", "tribodem charging ns/(p step)", "LAMMPS ns/(particle step)", "ours/M"),
         ("tribodem_charging", "tribodem", "tribodem charging ns/(p step)", "tribodem ns/(particle step)", "chg/unq"),
         ("tribodem_charged", "lammps_coul", "tribodem charged ns/(p step)", "LAMMPS coul/cut ns/(p step)", "ours/M"),
         ("tribodem_charged", "tribodem", "tribodem charged ns/(p step)", "tribodem ns/(particle step)", "q/unq")]
first = True
for ours, peer, ha, hb, hr in pairs:
    if not any(r["code"] == peer for r in rows) or not any(r["code"] == ours for r in rows):
        continue
    if not first:
        print()
    first = False
    print("%8s | %28s | %28s | %6s %15s" % ("N", ha, hb, "ratio", "ratio per rep"))
    print("%8s | %8s %9s %9s | %8s %9s %9s | %6s %15s" % ("", "median", "min", "max", "median", "min", "max", hr, "min..max"))
    for n in ns:
        get = lambda code: {int(r["rep"]): float(r["ns_per_particle_step"]) for r in rows if int(r["n"]) == n and r["code"] == code}
        a, b = get(ours), get(peer)
        if not a or not b:
            continue
        ra = [a[k] / b[k] for k in sorted(a) if k in b]
        print("%8d | %8.1f %9.1f %9.1f | %8.1f %9.1f %9.1f | %6.3f %7.3f..%.3f" % (
            n, st.median(a.values()), min(a.values()), max(a.values()),
            st.median(b.values()), min(b.values()), max(b.values()),
            st.median(a.values()) / st.median(b.values()), min(ra), max(ra)))
if first:  # nothing to compare with: tribodem alone
    for code in ("tribodem", "tribodem_charging"):
        if not any(r["code"] == code for r in rows):
            continue
        print("%8s | %28s" % ("N", code + " ns/(p step)"))
        print("%8s | %8s %9s %9s" % ("", "median", "min", "max"))
        for n in ns:
            a = [float(r["ns_per_particle_step"]) for r in rows if int(r["n"]) == n and r["code"] == code]
            print("%8d | %8.1f %9.1f %9.1f" % (n, st.median(a), min(a), max(a)))
PY
    echo "# ratio = median(tribodem) / median(peer); 'per rep' = min..max of tribodem/peer within each alternating repetition"
    echo "# raw results: $results"
} | tee "$rundir/table.txt"
