#!/usr/bin/env bash
# Threads (issue 22): wall and CPU time per unit strain with --threads 1 and --threads 2 at
# N = 8000 and 32,000, phi = 0.50 frictionless at the defaults (the subdomain preconditioner
# at these sizes). Each N starts from the warmed state of scripts/bench_scaling.sh (strain
# 0.05 from its packing, kept in WORK and shared with it) and runs a window of strain STRAIN
# (0.03: at 0.01 the set-up, ordering and first factorisation, is most of the window);
# REPEATS runs per thread count, interleaved (1, 2, 1, 2, ...) so that a change of the
# machine's load hits both alike. Prints the medians and the ratio 2 threads / 1 thread
# (wall: the speed-up asked is a ratio of at most 0.6; CPU: the threads' overhead).
# Usage: scripts/bench_threads.sh target/release
set -euo pipefail
source "$(dirname "$0")/bench_lib.sh"
thread_bench_settings "${1:-target/release}"
# wall and CPU s per unit strain of a run directory over strain $2 (its series' last row)
cost() { python3 - "$1" "$2" <<'PY'
import sys, pyarrow.parquet as pq
t = pq.read_table(sys.argv[1] + "/series.parquet")
w = float(sys.argv[2])
print("%.3f %.3f" % (t.column("wall_s").to_pylist()[-1] / w, t.column("cpu_s").to_pylist()[-1] / w))
PY
}
echo "| N | threads | wall s per unit strain (median of $REPEATS) | CPU s per unit strain | wall 2 / 1 | CPU 2 / 1 |"
echo "|---|---|---|---|---|---|"
for n in $SIZES; do
  scal_warm "$n" "$WARM"
  wall1=(); cpu1=(); wall2=(); cpu2=()
  for r in $(seq "$REPEATS"); do
    for t in 1 2; do
      rm -rf "$WORK/thr-run-$n"
      "$BIN/oobleck-shear" --quiet --threads "$t" --packing "$WORK/scal-warm-$n/final.h5" --out "$WORK/thr-run-$n" "${LARGE_N_TOLERANCES[@]}" --set time.strain="$STRAIN" \
        --set output.series_interval="$STRAIN" --set output.frame_interval=0 > /dev/null
      c=$(cost "$WORK/thr-run-$n" "$STRAIN")
      if [ "$t" = 1 ]; then wall1+=("${c% *}"); cpu1+=("${c#* }"); else wall2+=("${c% *}"); cpu2+=("${c#* }"); fi
    done
  done
  w1=$(printf '%s\n' "${wall1[@]}" | median); c1=$(printf '%s\n' "${cpu1[@]}" | median)
  w2=$(printf '%s\n' "${wall2[@]}" | median); c2=$(printf '%s\n' "${cpu2[@]}" | median)
  echo "| $n | 1 | $w1 | $c1 | | |"
  echo "| $n | 2 | $w2 | $c2 | $(awk -v a="$w2" -v b="$w1" 'BEGIN {printf "%.2f", a / b}') | $(awk -v a="$c2" -v b="$c1" 'BEGIN {printf "%.2f", a / b}') |"
done
