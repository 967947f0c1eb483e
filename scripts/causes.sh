#!/usr/bin/env bash
# Reproduces the table of VALIDATION.md "Causes of the rate effect".
# Usage: [RATES=1,120] scripts/causes.sh NAME CASE [--set PATH=VALUE ...]
# One strain-rate sweep of CASE (default 1 and 120 /s; v0 = rate L / 2) on the CPU
# reference, one thread, nice'd, into out/causes/NAME; dx = 1 mm unless a later --set
# particles.spacing=... overrides it. scripts/causes_table.py NAME... reads the results.
# The rows of the table (one line each) used the one-target N1-2 pair shipped until
# 2026-12-25 (commit caea082); the case files now hold the two-target 0.4 mm calibration.
#   disc:  B=cases/brazilian-2d-n1-2-calibrated.json   UCS: U=cases/ucs-2d-n1-2-calibrated.json
#   scripts/causes.sh disc-s1 $B                  (seeds: --set heterogeneity.seed=2, 3)
#   RATES=120 scripts/causes.sh disc-ramp0 $B --set loading.ramp_time=0   (also 1e-5, 2e-4)
#   scripts/causes.sh disc-av0 $B --set numerics.av_alpha=0 --set numerics.av_beta=0
#   scripts/causes.sh disc-arc20 $B --set loading.arc_degrees=20          (also 5; layers 1, 4)
#   scripts/causes.sh disc-pstrain $B --set dimension=2d-plane-strain
#   scripts/causes.sh disc-dx0.8 $B --set particles.spacing=8e-4           (and 4e-4)
#   scripts/causes.sh disc-wl $B $WL1       (weakest-link scaled strengths at dx = 1 mm)
#   scripts/causes.sh disc-dx0.8-wl $B --set particles.spacing=8e-4 $WL08
#   RATES=10,120 scripts/causes.sh disc-dx0.4-d1x100 $B --set particles.spacing=4e-4 --set material.D1=1.748e-2
#     (and --set material.D1=3.496e-3; --set loading.arc_degrees=20; --set numerics.kernel_correction=none;
#      --set numerics.smoothing=0.3 --set numerics.shepard_every=20; $UMOD)
#   RATES=1,120 scripts/causes.sh disc-dx0.4-av0 $B --set particles.spacing=4e-4 --set numerics.av_alpha=0 --set numerics.av_beta=0
#   scripts/causes.sh disc-st05 $B $T05      (and ucs-st05 $U $T05; disc-st2 $B $T2)
# Failures by mechanism (pressure cutoff or shear return), seed 1, dx = 1 mm:
#   cargo run --release --example failure_mechanism -- $B particles.spacing=1e-3 loading.v0=3 run.end_time=2.1667e-4
#   (1 /s: loading.v0=0.025 run.end_time=0.02; the block: $U loading.v0=1.8)
# The weakest-link sets: every mineral's sigma_t and sigma_c of the calibrated case times
# (A/A_0.4)^(-1/m), A = dx^2 the particle's area, m = 5 (quartz) or 50 (feldspar, biotite):
#   dx = 1 mm:   x 0.693145 (quartz), x 0.964012 (others)
#   dx = 0.8 mm: x 0.757858 (quartz), x 0.972655 (others)
WL1="--set heterogeneity.minerals.0.tensile_strength=1.039866e+08 --set heterogeneity.minerals.0.compressive_strength=1.014031e+09 --set heterogeneity.minerals.1.tensile_strength=8.722997e+07 --set heterogeneity.minerals.1.compressive_strength=8.506277e+08 --set heterogeneity.minerals.2.tensile_strength=4.766052e+07 --set heterogeneity.minerals.2.compressive_strength=4.647641e+08"
WL08="--set heterogeneity.minerals.0.tensile_strength=1.049189e+08 --set heterogeneity.minerals.0.compressive_strength=1.023122e+09 --set heterogeneity.minerals.1.tensile_strength=9.537395e+07 --set heterogeneity.minerals.1.compressive_strength=9.300441e+08 --set heterogeneity.minerals.2.tensile_strength=4.808783e+07 --set heterogeneity.minerals.2.compressive_strength=4.689310e+08"
# Uniform mineral moduli (the granite preset's E and nu for every mineral):
UMOD="--set heterogeneity.minerals.0.youngs_modulus=75.2e9 --set heterogeneity.minerals.0.poisson_ratio=0.2 --set heterogeneity.minerals.1.youngs_modulus=75.2e9 --set heterogeneity.minerals.1.poisson_ratio=0.2 --set heterogeneity.minerals.2.youngs_modulus=75.2e9 --set heterogeneity.minerals.2.poisson_ratio=0.2"
# Half the minerals' tensile strengths (sigma_c kept):
T05="--set heterogeneity.minerals.0.tensile_strength=5.393429e+07 --set heterogeneity.minerals.1.tensile_strength=6.292334e+07 --set heterogeneity.minerals.2.tensile_strength=2.471988e+07"
# Twice the minerals' tensile strengths:
T2="--set heterogeneity.minerals.0.tensile_strength=2.157372e+08 --set heterogeneity.minerals.1.tensile_strength=2.516934e+08 --set heterogeneity.minerals.2.tensile_strength=9.887953e+07"
# (pass them unquoted: scripts/causes.sh NAME CASE $WL1; copy the lines above into a
#  shell to define WL1, WL08, UMOD, T05 and T2 there.)
set -euo pipefail
name=$1; case=$2; shift 2
exec env RAYON_NUM_THREADS=1 nice -n 10 ./target/release/rocksph sweep "$case" \
  --rates "${RATES:-1,120}" --backend cpu \
  --set particles.spacing=1e-3 --set output.vtk_every=0 "$@" \
  --out "out/causes/$name"
