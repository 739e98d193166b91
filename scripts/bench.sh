#!/usr/bin/env bash
# Benchmarks of oobleck-pack and oobleck-shear (release build), printed as Markdown
# for BENCHMARKS.md. Usage: scripts/bench.sh target/release [quick]
# Each figure is the median of REPEATS runs; CPU seconds are user+system of the process.
set -euo pipefail
BIN=${1:-target/release}
REPEATS=${REPEATS:-3}
SIZES=${SIZES:-"500 2000 8000"}
WORK=${WORK:-bench-out}
mkdir -p "$WORK"
source "$(dirname "$0")/bench_lib.sh"

echo "## Machine"
echo
echo "- $(lscpu | grep 'Model name' | sed 's/ \+/ /g'), $(nproc) cores; $(free -g | awk '/Mem/ {print $2}') GiB"
echo "- commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown), $(date -u +%Y-%m-%d)"
echo
echo "## oobleck-pack"
echo
echo "| N | phi | median wall s | peak RSS MB | min gap (a) |"
echo "|---|---|---|---|---|"
for spec in "500 0.60" "100000 0.60"; do
  set -- $spec
  ts=(); mem=0
  for r in $(seq "$REPEATS"); do
    /usr/bin/time -f "%e %M" -o "$WORK/time.txt" "$BIN/oobleck-pack" --n "$1" --phi "$2" --seed "$r" -o "$WORK/pack-$1.h5" > "$WORK/pack-$1.txt"
    read -r t m < "$WORK/time.txt"; ts+=("$t"); mem=$(( m > mem ? m : mem ))
  done
  gap=$(grep -o 'min gap = [^ ]*' "$WORK/pack-$1.txt" | cut -d' ' -f4)
  echo "| $1 | $2 | $(printf '%s\n' "${ts[@]}" | median) | $(( mem / 1024 )) | $gap |"
done
echo
echo "## oobleck-shear: phi = 0.50, bidisperse 1:1.4, frictionless, full lubrication, delta = 1e-3, disp_max = 1e-3"
echo
echo "Each run starts from the state after a warm-up of strain 0.1 from the packing."
echo
echo "| N | integrator | strain | CPU s per unit strain (median) | steps per unit strain | neighbour s | assembly s | factorisation s | solve s | stress s | output s | factorisations | reused-factor solves (CG iterations) | L nnz |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for n in $SIZES; do
  strain=$(awk -v n="$n" 'BEGIN { s = 0.05 * 500 / n; if (s < 0.005) s = 0.005; print s }')
  "$BIN/oobleck-pack" --n "$n" --phi 0.50 --seed 1 -o "$WORK/shear-pack-$n.h5" > /dev/null
  "$BIN/oobleck-shear" --threads 1 --packing "$WORK/shear-pack-$n.h5" --out "$WORK/warm-$n" --set time.strain=0.1 --set output.series_interval=0.1 --set output.frame_interval=0 --quiet
  for integ in euler predictor-corrector; do
    rates=(); line=""
    for r in $(seq "$REPEATS"); do
      line=$("$BIN/oobleck-shear" --threads 1 --packing "$WORK/warm-$n/final.h5" --out "$WORK/run-$n" --set time.integrator=$integ --set time.strain="$strain" --set output.series_interval="$strain" --set output.frame_interval=0 | grep '^done')
      rates+=("$(echo "$line" | rate)")
    done
    steps=$(echo "$line" | steps)
    split=$(echo "$line" | sed 's/.*neighbour \([0-9.]*\) s, assembly \([0-9.]*\) s, factorisation \([0-9.]*\) s, solve \([0-9.]*\) s, stress \([0-9.]*\) s, output \([0-9.]*\) s.*/\1 | \2 | \3 | \4 | \5 | \6/')
    fac=$(echo "$line" | solver_counts | awk '{print $1 " | " $2 " (" $3 ")"}')
    lnnz=$(echo "$line" | sed 's/.*L nnz \([0-9]*\).*/\1/')
    echo "| $n | $integ | $strain | $(printf '%s\n' "${rates[@]}" | median) | $(awk -v s="$steps" -v g="$strain" 'BEGIN {printf "%.0f", s / g}') | $split | $fac | $lnnz |"
  done
done
