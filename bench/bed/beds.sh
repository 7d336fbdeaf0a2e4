# Sourced by the benchmarks (bench/size_sweep.sh, bench/threads.sh): the vibrated beds of bench/bed
# (10 layers of 3 mm spheres, periodic x,y) at N = 2000 to 1e6, kept in $rundir. The 2000 and 20000
# beds are settled there (or reused), the 200000 and 1e6 ones tiled from the 20000 one by
# bench/bed/tile.py (2 x 5 and 10 x 5 tiles, numbered slice by slice as the placement numbers a
# bed). Needs $rundir, $tribodem, $py.
# (Called in command substitutions, where `set -e` does not hold: each step returns its failure.)

box_for() {  # N: the container of the N bed
    case $1 in
        2000) echo "[0.04,0.04,0.15]" ;;
        20000) echo "[0.2,0.08,0.15]" ;;
        200000) echo "[0.4,0.4,0.15]" ;;
        1000000) echo "[2.0,0.4,0.15]" ;;
        *) echo "${0##*/}: no box for N=$1 (2000, 20000, 200000 or 1000000)" >&2; return 1 ;;
    esac
}

settled() {  # N: the settled bed's CSV, settled here when missing
    local bed=$rundir/bed_$1/particles/000000.csv
    if [[ ! -s $bed ]]; then
        echo "== settling the $1 bed" >&2
        rm -rf "$rundir/bed_$1"
        "$tribodem" run bench/bed/scenario.toml --out "$rundir/bed_$1" --quiet \
            --set "species.0.count=$1" --set "container.size=$(box_for "$1")" >&2 || return 1
    fi
    echo "$bed"
}

tiled() {  # N TX TY [CHUNK GROUP]: the 20000 bed tiled TX x TY times into bed_N.csv (bench/bed/tile.py)
    local out=$rundir/bed_$1.csv
    shift
    if [[ ! -s $out ]]; then
        echo "== tiling the 20000 bed $1 x $2 times" >&2
        local src
        src=$(settled 20000) || return 1
        "$py" bench/bed/tile.py "$src" "$out" "$@" || return 1
    fi
    echo "$out"
}

bed_for() {  # N: the CSV of the N bed, made when missing
    box_for "$1" > /dev/null || return 1
    case $1 in
        2000 | 20000) settled "$1" ;;
        200000) tiled 200000 2 5 ;;
        1000000) tiled 1000000 10 5 ;;
    esac
}
