#!/usr/bin/env bash
# Cost and memory against N (issue 7): phi = 0.50 frictionless, full lubrication,
# disp_max = 1e-3, predictor-corrector, default solver tolerance; each row starts from
# the state after a warm-up of strain 0.05 from the packing and runs a short strain. Printed as
# Markdown. Usage: scripts/bench_scaling.sh target/release
# ROWS lists "N method [subdomain_size]" (without a size: the scene default); REPEATS runs
# per row (median CPU s).
set -euo pipefail
BIN=${1:-target/release}
REPEATS=${REPEATS:-3}
WORK=${WORK:-bench-out}
ROWS=${ROWS:-"500 direct;2000 direct;8000 direct;2000 subdomains;8000 subdomains;32000 subdomains"}
mkdir -p "$WORK"
source "$(dirname "$0")/bench_lib.sh"
echo "| N | method | strain | CPU s per unit strain (median) | CPU s per particle per unit strain | steps per unit strain | CG iterations per solve | factor nnz per particle | peak RSS kB per particle |"
echo "|---|---|---|---|---|---|---|---|---|"
IFS=';' read -ra rows <<< "$ROWS"
for row in "${rows[@]}"; do
  set -- $row
  n=$1; method=$2; size=${3:-}
  size_set=(); [ -n "$size" ] && size_set=(--set solver.subdomain_size="$size")
  # every N from the same sheared state (strain 0.05 from its packing), over a window of
  # at least strain 0.01 (about 40 steps: short windows follow the fluctuating top speed)
  strain=$(awk -v n="$n" 'BEGIN { s = 0.05 * 500 / n; if (s < 0.01) s = 0.01; print s }')
  warm=0.05
  scal_warm "$n" "$warm"
  rates=(); mem=0; line=""
  for r in $(seq "$REPEATS"); do
    line=$(/usr/bin/time -f "RSS %M" "$BIN/oobleck-shear" --threads 1 --packing "$WORK/scal-warm-$n/final.h5" --out "$WORK/scal-run-$n" "${LARGE_N_TOLERANCES[@]}" --set time.strain="$strain" --set output.series_interval="$strain" --set output.frame_interval=0 --set solver.method="$method" "${size_set[@]}" 2>&1 | grep '^done\|^RSS' | tr '\n' ' ')
    rates+=("$(echo "$line" | rate)")
    m=$(echo "$line" | sed 's/.*RSS \([0-9]*\).*/\1/'); mem=$(( m > mem ? m : mem ))
  done
  steps=$(echo "$line" | steps)
  its=$(echo "$line" | solver_counts)
  lnnz=$(echo "$line" | sed 's/.*L nnz \([0-9]*\).*/\1/')
  med=$(printf '%s\n' "${rates[@]}" | median)
  label=$method; [ "$method" = subdomains ] && label="subdomains of ${size:-default size}"
  echo "| $n | $label | $strain | $med | $(awk -v c="$med" -v n="$n" 'BEGIN {printf "%.4f", c / n}') | $(awk -v s="$steps" -v g="$strain" 'BEGIN {printf "%.0f", s / g}') | $(echo "$its" | awk '{printf "%.1f", $3 / ($1 + $2)}') | $(awk -v l="$lnnz" -v n="$n" 'BEGIN {printf "%.0f", l / n}') | $(awk -v m="$mem" -v n="$n" 'BEGIN {printf "%.1f", m / n}') |"
done
