#!/usr/bin/env bash
# What sets the step of the critical-load DST point (BENCHMARKS.md, "What sets the DST step"):
# steps and CPU seconds per unit strain over a window of strain from one warmed state, per
# error tolerance, with explicit and implicit friction springs. If the error estimate set the
# step, a tolerance 10x looser would take sqrt(10) ~ 3.2x fewer steps (the estimate of a
# second-order step grows like dt^2); a step pinned by the stability of the explicit contact
# springs barely moves. N = 500, phi = 0.56, sigma/sigma_0 = 3, the stiffness of make
# study-dst kept fixed, one thread. Usage: scripts/bench_dst_tolerance.sh target/release.
set -euo pipefail
BIN=${1:-target/release}
REPEATS=${REPEATS:-3}
WINDOW=${WINDOW:-0.02}
WORK=${WORK:-bench-out/dst-tolerance}
mkdir -p "$WORK"
SCENE=(--scene pipelines/scenes/dst.toml --set control.stress=3 --set contact.kn=6000 --set friction.kt=3000 --set contact.adapt_strain=0)
source "$(dirname "$0")/bench_lib.sh"
"$BIN/oobleck-pack" --n 500 --phi 0.56 --seed 1 -o "$WORK/pack.h5" > /dev/null
"$BIN/oobleck-shear" --threads 1 --packing "$WORK/pack.h5" --out "$WORK/warm" --force --quiet "${SCENE[@]}" \
  --set time.strain=0.3 --set output.series_interval=0.3 --set output.frame_interval=0
echo "Commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown), $(date -u +%Y-%m-%d), $(nproc) cores; window $WINDOW strain from strain 0.3; CPU: median of $REPEATS runs."
echo
echo "| time.tolerance | implicit springs | steps (rejected) | CPU s per unit strain | steps set by |"
echo "|---|---|---|---|---|"
for implicit in false true; do
  for tol in 3e-5 1e-4 3e-4 1e-3; do
    cpu=() line=""
    for _ in $(seq "$REPEATS"); do
      line=$("$BIN/oobleck-shear" --threads 1 --packing "$WORK/warm/final.h5" --allow-overlap --out "$WORK/run" --force "${SCENE[@]}" \
        --set time.strain="$WINDOW" --set output.series_interval="$WINDOW" --set output.frame_interval=0 \
        --set time.tolerance="$tol" --set time.implicit_springs="$implicit" | grep '^done')
      cpu+=("$(echo "$line" | rate)")
    done
    echo "| $tol | $implicit | $(echo "$line" | steps_rejected) | $(printf '%s\n' "${cpu[@]}" | median) | $(echo "$line" | set_by) |"
  done
done
