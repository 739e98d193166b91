#!/usr/bin/env bash
# Two builds of oobleck-shear (or two settings of one) over the same window from the same
# warmed state, alternating, one thread (BENCHMARKS.md, "Switched dashpots"): CPU s per
# unit strain of each run, their medians, and the median of the pairs' ratios A / B, with
# the steps, factorisations and CG iterations of each (exact: they repeat run to run).
# The warmed states are those of scripts/bench_ab.sh in $WORK (warm-frictionless,
# warm-frictional, warm-dst; made by a run of it).
# Usage: scripts/bench_pair.sh PAIRS STATE WINDOW BIN_A BIN_B [SCENE ARGS...]
#   e.g. scripts/bench_pair.sh 5 frictional 0.1 old/oobleck-shear target/release/oobleck-shear \
#          --scene pipelines/scenes/accuracy-frictional.toml
# A binary without --threads (a build before threads) runs without the flag (window_run).
set -euo pipefail
WORK=${WORK:-bench-out/ab}
n=${1:?usage: bench_pair.sh PAIRS STATE WINDOW BIN_A BIN_B [SCENE ARGS...]}
state=$2; win=$3; A=$4; B=$5
shift 5
source "$(dirname "$0")/bench_lib.sh"
# "cpu steps factorisations iterations" of one run
one() {
  local line
  line=$(window_run "$@" 2>/dev/null)
  echo "$(echo "$line" | rate) $(echo "$line" | steps) $(echo "$line" | solver_counts | awk '{print $1, $3}')"
}
for _ in $(seq "$n"); do
  echo "$(one "$A" "$state" "$win" "$@") | $(one "$B" "$state" "$win" "$@")"
done | python3 -c '
import sys, statistics as st
rows = [l.split("|") for l in sys.stdin]
A = [list(map(float, r[0].split())) for r in rows]
B = [list(map(float, r[1].split())) for r in rows]
ratios = [a[0] / b[0] for a, b in zip(A, B)]
for name, runs in (("A", A), ("B", B)):
    print("%s: CPU s per unit strain, median %.2f (runs %s); steps %d, factorisations %d, CG iterations %d"
          % (name, st.median(r[0] for r in runs), " ".join("%.1f" % r[0] for r in runs), runs[0][1], runs[0][2], runs[0][3]))
print("A / B: median of the pairs %.2f (%.2f to %.2f, %d pairs)" % (st.median(ratios), min(ratios), max(ratios), len(ratios)))
'
