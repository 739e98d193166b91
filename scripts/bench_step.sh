#!/usr/bin/env bash
# The step rule's cost at N = 500 (BENCHMARKS.md, "Error-controlled steps"): CPU seconds per
# unit strain at the current defaults against the previous ones (the displacement rule
# disp_max = 1e-3, a fresh factor at every neighbour-list rebuild and after any CG solve of
# more than 5 iterations, the friction springs' step limit at half their relaxation time), run alternately from the same warmed state over the same window,
# in three scenes:
#   frictionless  phi 0.50, the default scene;
#   frictional    phi 0.55, mu = 1, rate control (pipelines/scenes/accuracy-frictional.toml);
#   dst           phi 0.56, the critical-load model under stress control at sigma/sigma_0 = 3
#                 (pipelines/scenes/dst.toml with the stiffness of make study-dst, kept fixed).
# One thread per run (CPU seconds of the physics, not of idle workers). Usage:
# scripts/bench_step.sh target/release. Prints a Markdown table: median of REPEATS
# runs (default 3) of each, and the ratio old / new.
set -euo pipefail
BIN=${1:-target/release}
REPEATS=${REPEATS:-3}
WORK=${WORK:-bench-out/step}
mkdir -p "$WORK"
OLD=(--set time.tolerance=0 --set solver.refactor_budget=0 --set solver.refactor_on_relist=true --set time.spring_step_fraction=0.5)
source "$(dirname "$0")/bench_lib.sh"

# scene name, phi, warm-up strain, window, then the oobleck-shear arguments of the scene
bench() {
  local name=$1 phi=$2 warm=$3 window=$4
  shift 4
  local pack="$WORK/pack-$name.h5"
  "$BIN/oobleck-pack" --n 500 --phi "$phi" --seed 1 -o "$pack" > /dev/null
  "$BIN/oobleck-shear" --threads 1 --packing "$pack" --out "$WORK/warm-$name" --force --quiet "$@" \
    --set time.strain="$warm" --set output.series_interval="$warm" --set output.frame_interval=0
  local new=() old=() line_new="" line_old=""
  for _ in $(seq "$REPEATS"); do
    for which in new old; do
      local extra=()
      [ "$which" = old ] && extra=("${OLD[@]}")
      local line
      line=$("$BIN/oobleck-shear" --threads 1 --packing "$WORK/warm-$name/final.h5" --allow-overlap --out "$WORK/run-$name" --force "$@" \
        --set time.strain="$window" --set output.series_interval="$window" --set output.frame_interval=0 "${extra[@]}" | grep '^done')
      if [ "$which" = new ]; then new+=("$(echo "$line" | rate)"); line_new=$line; else old+=("$(echo "$line" | rate)"); line_old=$line; fi
    done
  done
  local mn mo
  mn=$(printf '%s\n' "${new[@]}" | median)
  mo=$(printf '%s\n' "${old[@]}" | median)
  echo "| $name | $window | $mo ($(echo "$line_old" | steps) steps) | $mn ($(echo "$line_new" | steps) steps) | $(awk -v a="$mo" -v b="$mn" 'BEGIN {printf "%.1f", a / b}') | $(echo "$line_new" | set_by) |"
}

echo "Commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown), $(date -u +%Y-%m-%d), $(nproc) cores; median of $REPEATS runs each, alternating."
echo
echo "| scene | window (strain) | previous defaults: CPU s per unit strain | current defaults | old / new | current: steps set by |"
echo "|---|---|---|---|---|---|"
bench frictionless 0.50 0.5 0.5
bench frictional 0.55 0.3 0.1 --scene pipelines/scenes/accuracy-frictional.toml
bench dst 0.56 0.3 0.05 --scene pipelines/scenes/dst.toml --set control.stress=3 --set contact.kn=6000 --set friction.kt=3000 \
  --set contact.adapt_strain=0
