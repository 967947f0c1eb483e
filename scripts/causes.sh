#!/usr/bin/env bash
# Reproduces the table of VALIDATION.md "Causes of the rate effect".
# Usage: [RATES=1,120] scripts/causes.sh NAME CASE [--set PATH=VALUE ...]
# One strain-rate sweep of CASE (default 1 and 120 /s; v0 = rate L / 2) on the CPU
# reference, one thread, nice'd, into out/causes/NAME; dx = 1 mm unless a later --set
# particles.spacing=... overrides it. scripts/causes_table.py NAME... reads the results.
# The rows of the table (one line each):
#   disc:  B=cases/brazilian-2d-n1-2-calibrated.json   UCS: U=cases/ucs-2d-n1-2-calibrated.json
#   scripts/causes.sh disc-s1 $B                  (seeds: --set heterogeneity.seed=2, 3)
#   RATES=120 scripts/causes.sh disc-ramp0 $B --set loading.ramp_time=0   (also 1e-5, 2e-4)
#   scripts/causes.sh disc-av0 $B --set numerics.av_alpha=0 --set numerics.av_beta=0
#   scripts/causes.sh disc-arc20 $B --set loading.arc_degrees=20          (also 5; layers 1, 4)
#   scripts/causes.sh disc-pstrain $B --set dimension=2d-plane-strain
#   scripts/causes.sh disc-dx0.8 $B --set particles.spacing=8e-4           (and 4e-4)
set -euo pipefail
name=$1; case=$2; shift 2
exec env RAYON_NUM_THREADS=1 nice -n 10 ./target/release/rocksph sweep "$case" \
  --rates "${RATES:-1,120}" --backend cpu \
  --set particles.spacing=1e-3 --set output.vtk_every=0 "$@" \
  --out "out/causes/$name"
