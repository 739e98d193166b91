#!/usr/bin/env bash
# A/B of two builds of oobleck-shear (BENCHMARKS.md, "Speed round 2, continued"): CPU
# seconds per unit strain and steps of BASE and NEW, alternating, over the same window from
# the same warmed state (made once by NEW's oobleck-pack and oobleck-shear), one thread per
# run, in the scenes of scripts/bench_step.sh:
#   frictionless  phi 0.50, the default scene;
#   frictional    phi 0.55, mu = 1, rate control (pipelines/scenes/accuracy-frictional.toml);
#   dst           phi 0.56, the critical-load model at sigma/sigma_0 = 3, kn 6000, kt 3000;
# and, for NEW only, the frictional scene without the tangential dashpot (friction.tau_t = 0)
# with explicit against implicit springs (time.implicit_springs).
# Usage: scripts/bench_ab.sh BASE_BIN_DIR NEW_BIN_DIR (e.g. a worktree's target/release and
# target/release). Prints a Markdown table of medians of REPEATS runs (default 3).
set -euo pipefail
BASE=${1:?usage: bench_ab.sh BASE_BIN_DIR NEW_BIN_DIR}
NEW=${2:?usage: bench_ab.sh BASE_BIN_DIR NEW_BIN_DIR}
REPEATS=${REPEATS:-3}
WORK=${WORK:-bench-out/ab}
mkdir -p "$WORK"
FRIC=(--scene pipelines/scenes/accuracy-frictional.toml)
DST=(--scene pipelines/scenes/dst.toml --set control.stress=3 --set contact.kn=6000 --set friction.kt=3000 --set contact.adapt_strain=0)
source "$(dirname "$0")/bench_lib.sh"
# "steps cpu" of a run's done line
cost() { grep '^done' | sed 's/.*, \([0-9]*\) steps .*(\([0-9.]*\) cpu s per unit strain).*/\1 \2/'; }

# name phi warm-up: the warmed state of a scene (the scene's arguments follow)
warm() {
  local name=$1 phi=$2 strain=$3
  shift 3
  "$NEW/oobleck-pack" --n 500 --phi "$phi" --seed 1 -o "$WORK/pack-$name.h5" > /dev/null
  "$NEW/oobleck-shear" --threads 1 --packing "$WORK/pack-$name.h5" --out "$WORK/warm-$name" --force --quiet "$@" \
    --set time.strain="$strain" --set output.series_interval="$strain" --set output.frame_interval=0
}
# label warm-state window bin-dir: one run; prints "steps cpu" (the scene's arguments follow)
one() {
  local state=$1 window=$2 bin=$3
  shift 3
  window_run "$bin/oobleck-shear" "$state" "$window" "$@" | cost
}
# row label state window: A (first bin dir and arguments) against B, alternating
row() {
  local label=$1 state=$2 window=$3 bin_a=$4 bin_b=$5 args_a=$6 args_b=$7
  local a=() b=() sa="" sb=""
  for _ in $(seq "$REPEATS"); do
    read -r sa ca <<< "$(one "$state" "$window" "$bin_a" ${args_a})"
    read -r sb cb <<< "$(one "$state" "$window" "$bin_b" ${args_b})"
    a+=("$ca"); b+=("$cb")
  done
  local ma mb
  ma=$(printf '%s\n' "${a[@]}" | median); mb=$(printf '%s\n' "${b[@]}" | median)
  echo "| $label | $window | $ma ($sa steps) | $mb ($sb steps) | $(awk -v x="$ma" -v y="$mb" 'BEGIN {printf "%.2f", x / y}') |"
}

warm frictionless 0.50 0.5
warm frictional 0.55 0.3 "${FRIC[@]}"
warm dst 0.56 0.3 "${DST[@]}"
echo "BASE $BASE ($("$BASE/oobleck-shear" --version | head -1)), NEW $NEW ($("$NEW/oobleck-shear" --version | head -1)), $(date -u +%Y-%m-%d), $(nproc) cores; medians of $REPEATS, alternating."
echo
echo "| scene | window (strain) | A: CPU s per unit strain | B | A / B |"
echo "|---|---|---|---|---|"
row "frictionless, BASE / NEW" frictionless 0.5 "$BASE" "$NEW" "" ""
row "frictional, BASE / NEW" frictional 0.1 "$BASE" "$NEW" "${FRIC[*]}" "${FRIC[*]}"
row "dst, BASE / NEW" dst 0.05 "$BASE" "$NEW" "${DST[*]}" "${DST[*]}"
row "frictional tau_t = 0, NEW explicit / implicit springs" frictional 0.05 "$NEW" "$NEW" \
  "${FRIC[*]} --set friction.tau_t=0" "${FRIC[*]} --set friction.tau_t=0 --set time.implicit_springs=true"
