#!/usr/bin/env bash
# The strain-rate series of VALIDATION.md (issue 4): the thesis' chapter 8 2-D
# plane-stress UCS and Brazilian scenes (cases/ucs-2d*.json, cases/brazilian-2d*.json)
# at the given strain rates, for the homogeneous and Weibull (m = 3, 5, 10)
# specimens, each run to 70 % of its peak after the peak; then one markdown table
# row per scene and rate with the strength (UCS: peak average platen stress;
# Brazilian: 2 P_max / (pi D t)), the wall time of each run and the backend.
#
#   scripts/strain-rate-series.sh run OUT_ROOT ucs|brazilian RATE...
#   scripts/strain-rate-series.sh table OUT_ROOT ucs|brazilian RATE...
#
# Environment: SPACING (m, default 4e-4: the thesis resolution), BACKEND (cpu),
# SPECIMENS (default "homog m3 m5 m10"), JOBS (runs at a time, default 1; each
# run then gets RAYON_NUM_THREADS = nproc / JOBS), ROCKSPH (the binary, default
# target/release/rocksph). The loading speed is v0 = rate L / 2 (L = 30 mm tall
# UCS specimen, D = 50 mm disc), as in the case descriptions.
set -euo pipefail

mode=${1:?usage: $0 run|table OUT_ROOT ucs|brazilian RATE...}
root=${2:?OUT_ROOT}
scene=${3:?ucs|brazilian}
shift 3
rates=("$@")
[ ${#rates[@]} -gt 0 ] || { echo "give at least one strain rate (1/s)" >&2; exit 2; }
spacing=${SPACING:-4e-4}
backend=${BACKEND:-cpu}
specimens=${SPECIMENS:-homog m3 m5 m10}
jobs=${JOBS:-1}
bin=${ROCKSPH:-target/release/rocksph}
case $scene in
ucs) base=cases/ucs-2d; length=0.03 ;;
brazilian) base=cases/brazilian-2d; length=0.05 ;;
*) echo "scene must be ucs or brazilian, not '$scene'" >&2; exit 2 ;;
esac

case_of() { # specimen -> case file
    if [ "$1" = homog ]; then echo "$base.json"; else echo "$base-weibull-$1.json"; fi
}
dir_of() { echo "$root/$scene-$1-$2-dx$spacing"; }

# A field of summary.json (pretty-printed, one field per line).
field() { sed -n "s/^ *\"$2\": *\"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}$/\1/p" "$1/summary.json" | head -1; }

if [ "$mode" = run ]; then
    [ -x "$bin" ] || { echo "build first: cargo build --release" >&2; exit 2; }
    threads=$(($(nproc) / jobs)); [ "$threads" -ge 1 ] || threads=1
    for rate in "${rates[@]}"; do
        for sp in $specimens; do
            v0=$(awk -v r="$rate" -v l="$length" 'BEGIN { printf "%.6g", r * l / 2 }')
            # Time to a nominal strain of 2 % plus the ramp: the stop criterion ends it.
            end=$(awk -v r="$rate" 'BEGIN { printf "%.6g", 0.02 / r + 1e-4 }')
            echo "$(case_of "$sp") $(dir_of "$sp" "$rate") $v0 $end"
        done
    done | xargs -P "$jobs" -L 1 sh -c '
        RAYON_NUM_THREADS='"$threads"' "'"$bin"'" run "$0" --backend '"$backend"' --out "$1" --force \
            --set particles.spacing='"$spacing"' --set loading.v0="$2" --set run.end_time="$3" \
            --set output.vtk_every=0 > "$1.log" 2>&1 && echo "done $1" || echo "FAILED $1 (see $1.log)"'
    exit 0
fi

[ "$mode" = table ] || { echo "mode must be run or table" >&2; exit 2; }
key=peak_stress
[ "$scene" = brazilian ] && key=tensile_strength
printf '| rate (1/s) |'
for sp in $specimens; do printf ' %s (MPa) | wall (s) |' "$sp"; done
printf ' backend |\n|---|'
for sp in $specimens; do printf -- '---|---|'; done
printf -- '---|\n'
for rate in "${rates[@]}"; do
    printf '| %s |' "$rate"
    be=""
    for sp in $specimens; do
        d=$(dir_of "$sp" "$rate")
        if [ -f "$d/summary.json" ]; then
            v=$(field "$d" "$key"); w=$(field "$d" wall_seconds); be=$(field "$d" backend)
            awk -v v="$v" -v w="$w" 'BEGIN { printf " %.2f | %.0f |", v / 1e6, w }'
        else
            printf ' not run | |'
        fi
    done
    printf ' %s |\n' "${be:-}"
done
