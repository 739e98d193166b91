#!/usr/bin/env bash
# What the machine allows two threads (issue 22): the slowdown of a one-thread run when a
# second one-thread run shares the machine, next to the speed-up of one two-thread run.
# Two independent runs share nothing but the machine (memory bandwidth, the last-level
# cache), so the factor s = (wall of each of two side by side) / (wall of one alone) is
# the machine's contention on this workload; a two-thread run of the same work, split
# perfectly and with no overhead, meets the same contention, so s / 2 is the best
# two-thread / one-thread wall ratio the machine allows. Reported per phase (assembly,
# solve) and in all, from the `done:` line of oobleck-shear.
# The runs are those of scripts/bench_threads.sh: phi = 0.50 frictionless at the defaults,
# N = 8000 and 32,000 from the warmed state of scripts/bench_scaling.sh (kept in WORK and
# shared with both), a window of strain STRAIN; REPEATS rounds, each round in the order
# alone, side by side, two threads, so that a change of the machine's load hits all alike.
# Prints the medians.
# Usage: scripts/bench_side_by_side.sh target/release
set -euo pipefail
source "$(dirname "$0")/bench_lib.sh"
thread_bench_settings "${1:-target/release}"
# wall s, assembly s and solve s of a run: `done:` line on stdin
phases() { sed 's/.*wall \([0-9.]*\) s,.*assembly \([0-9.]*\) s,.*, solve \([0-9.]*\) s,.*/\1 \2 \3/'; }
# one run of oobleck-shear with $2 threads into $WORK/$1, its phases on stdout
run() {
  rm -rf "${WORK:?}/$1"
  "$BIN/oobleck-shear" --threads "$2" --packing "$WORK/scal-warm-$n/final.h5" --out "$WORK/$1" "${LARGE_N_TOLERANCES[@]}" --set time.strain="$STRAIN" \
    --set output.series_interval="$STRAIN" --set output.frame_interval=0 | grep '^done:' | phases
}
field() { awk -v k="$1" '{print $k}'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", a / b}'; }
echo "| N | phase | one run alone, s | each of two side by side, s | contention s | best 2-thread ratio s / 2 | 2-thread run, s | 2-thread / 1-thread |"
echo "|---|---|---|---|---|---|---|---|"
for n in $SIZES; do
  scal_warm "$n" "$WARM"
  alone=(); pair=(); two=()
  for r in $(seq "$REPEATS"); do
    alone+=("$(run sbs-alone-$n 1)")
    run sbs-a-$n 1 > "$WORK/sbs-a-$n.txt" &
    run sbs-b-$n 1 > "$WORK/sbs-b-$n.txt"
    wait
    # each of the two: their mean, phase by phase
    pair+=("$(paste -d ' ' "$WORK/sbs-a-$n.txt" "$WORK/sbs-b-$n.txt" | awk '{printf "%.3f %.3f %.3f", ($1 + $4) / 2, ($2 + $5) / 2, ($3 + $6) / 2}')")
    two+=("$(run sbs-two-$n 2)")
  done
  for k in 1 2 3; do
    name=$(echo "all assembly solve" | field "$k")
    a=$(printf '%s\n' "${alone[@]}" | field "$k" | median)
    p=$(printf '%s\n' "${pair[@]}" | field "$k" | median)
    t=$(printf '%s\n' "${two[@]}" | field "$k" | median)
    s=$(ratio "$p" "$a")
    echo "| $n | $name | $a | $p | $s | $(awk -v s="$s" 'BEGIN {printf "%.2f", s / 2}') | $t | $(ratio "$t" "$a") |"
  done
done
