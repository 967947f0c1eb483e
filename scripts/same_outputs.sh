#!/usr/bin/env bash
# Do two rocksph binaries give the same outputs? The check for a refactor that
# must change no number.
#
#   scripts/same_outputs.sh OLD_BIN NEW_BIN [OUT_DIR]
#
# Runs a set of small scenes that between them exercise every pass and shader
# variant (2-D and 3-D, elastic and damage, each damage law, energy, platens
# free, fixed and in tension, diametral arcs, smoothing + Shepard, moduli
# scatter, Voronoi minerals, artificial stress, confinement) with both
# binaries on the CPU path, and compares every output file byte for byte
# (history.csv and each VTK snapshot; summary.json without its timing and
# adapter keys). BACKEND=gpu runs them on the GPU path instead (lavapipe
# here); GPU outputs should also be bitwise equal when no shader changed, but
# only with lavapipe on one thread (LP_NUM_THREADS=1, set here unless given):
# the binning ranks the particles of a cell with atomics, so on several
# threads the order of the neighbour sums, and the last bits, vary from run to
# run of the same binary.
# SCENES="name1 name2" runs a subset. OLD_SETS / NEW_SETS add --set overrides
# to one binary only (e.g. NEW_SETS=output.vtk_zlib_level=0 writes uncompressed
# snapshots, byte-comparable with a binary from before snapshot compression). Exit status: 0 when every scene matches,
# 1 otherwise (the differing files are listed).
set -uo pipefail

old=${1:?usage: same_outputs.sh OLD_BIN NEW_BIN [OUT_DIR]}
new=${2:?usage: same_outputs.sh OLD_BIN NEW_BIN [OUT_DIR]}
out=${3:-/tmp/rocksph-same-outputs}
backend=${BACKEND:-cpu}
if [ "$backend" = gpu ]; then export LP_NUM_THREADS=${LP_NUM_THREADS:-1}; fi
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
c="$root/cases"

# name | case | --set overrides (space-separated PATH=VALUE)
scenes=(
  "disc-voronoi|$c/brazilian-2d-n1-2-calibrated.json|particles.spacing=2e-3 loading.v0=3 loading.ramp_time=5e-6 run.max_steps=1500 output.vtk_every=500"
  "disc-arcs20|$c/brazilian-2d.json|particles.spacing=2e-3 loading.arc_degrees=20 loading.v0=3 loading.ramp_time=5e-6 run.max_steps=1500 output.vtk_every=500"
  "disc-explicit|$c/brazilian-2d-n1-2-calibrated.json|particles.spacing=2e-3 material.damage_update=\"explicit\" loading.v0=3 loading.ramp_time=5e-6 run.max_steps=1500 output.vtk_every=500"
  "disc-crackband|$c/brazilian-2d-n1-2-calibrated.json|particles.spacing=2e-3 material.regularisation={\"kind\":\"crack-band\",\"length\":0.01} loading.v0=3 loading.ramp_time=5e-6 run.max_steps=1500 output.vtk_every=500"
  "disc-damagerate|$c/brazilian-2d-n1-2-calibrated.json|particles.spacing=2e-3 material.regularisation={\"kind\":\"damage-rate\",\"time\":5e-6} loading.v0=3 loading.ramp_time=5e-6 run.max_steps=1500 output.vtk_every=500"
  "ucs-energy|$c/ucs-2d.json|particles.spacing=2e-3 numerics.energy=true loading.v0=3 loading.ramp_time=5e-6 run.max_steps=1500 output.vtk_every=500"
  "ucs-fixed-moduli|$c/ucs-2d-weibull-m5.json|particles.spacing=2e-3 loading.lateral=\"fixed\" heterogeneity.moduli={\"shape\":5} loading.v0=3 loading.ramp_time=5e-6 run.max_steps=1500 output.vtk_every=500"
  "ucs-smooth-shepard|$c/ucs-2d.json|particles.spacing=2e-3 numerics.smoothing=0.1 numerics.shepard_every=20 loading.v0=3 loading.ramp_time=5e-6 run.max_steps=1500 output.vtk_every=500"
  "biaxial-confined|$c/biaxial-2d.json|particles.spacing=2e-3 loading.confinement=5e6 loading.v0=3 loading.ramp_time=5e-6 run.max_steps=1500 output.vtk_every=500"
  "tension|$c/tension-2d.json|loading.v0=0.6 loading.ramp_time=5e-6 run.max_steps=2000 output.vtk_every=1000"
  "rubber-rings|$c/rubber-rings-2d.json|run.max_steps=200 output.vtk_every=100"
  "cylinder-3d|$c/ucs-3d-cylinder.json|particles.spacing=4e-3 run.max_steps=40 output.vtk_every=20"
  "granite-3d|$c/ucs-3d-granite-sample1-coarse.json|loading.v0=6 loading.ramp_time=5e-6 run.max_steps=400 output.vtk_every=200"
)

strip_summary() {
  python3 - "$1" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
for k in ("wall_seconds", "particle_steps_per_second", "adapter", "adapter_driver", "adapter_api", "gpu_submissions", "gpu_blocking_readbacks"):
    d.pop(k, None)
print(json.dumps(d, sort_keys=True, indent=1))
EOF
}

mkdir -p "$out"
status=0
for entry in "${scenes[@]}"; do
  IFS='|' read -r name case sets <<<"$entry"
  if [ -n "${SCENES:-}" ] && [[ " $SCENES " != *" $name "* ]]; then continue; fi
  args=()
  for s in $sets; do args+=(--set "$s"); done
  for which in old new; do
    bin=$old; extra=${OLD_SETS:-}
    if [ "$which" = new ]; then bin=$new; extra=${NEW_SETS:-}; fi
    run_args=("${args[@]}")
    for s in $extra; do run_args+=(--set "$s"); done
    rm -rf "$out/$which/$name"
    if ! RAYON_NUM_THREADS=1 "$bin" run "$case" --backend "$backend" "${run_args[@]}" \
        --out "$out/$which/$name" >"$out/$which-$name.log" 2>&1; then
      mkdir -p "$out/$which/$name"
      echo "$name: the $which binary failed (log: $out/$which-$name.log)"
      tail -3 "$out/$which-$name.log"
      status=1
    fi
  done
  differ=0
  while IFS= read -r f; do
    a="$out/old/$name/$f"; b="$out/new/$name/$f"
    if [ ! -f "$b" ]; then echo "$name: $f missing from the new outputs"; differ=1; continue; fi
    if [ "$(basename "$f")" = summary.json ]; then
      if ! diff <(strip_summary "$a") <(strip_summary "$b") >/dev/null; then
        echo "$name: $f differs"; differ=1
      fi
    elif ! cmp -s "$a" "$b"; then
      echo "$name: $f differs"; differ=1
    fi
  done < <(cd "$out/old/$name" 2>/dev/null && find . -type f | sort)
  extra=$(cd "$out/new/$name" 2>/dev/null && find . -type f | sort | while read -r f; do [ -f "$out/old/$name/$f" ] || echo "$f"; done)
  if [ -n "$extra" ]; then echo "$name: new outputs not in the old: $extra"; differ=1; fi
  n=$(cd "$out/old/$name" 2>/dev/null && find . -type f | wc -l)
  if [ "$differ" = 0 ]; then echo "$name: same ($n files)"; else status=1; fi
done
exit $status
