# Shared helpers of the benchmark scripts (sourced, not run): the median of numbers on
# stdin, and fields of oobleck-shear's `done:` line on stdin.
median() { sort -g | awk '{a[NR]=$1} END {if (NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }
# CPU seconds per unit strain
rate() { sed 's/.*(\([0-9.]*\) cpu s per unit strain).*/\1/'; }
# steps taken
steps() { sed 's/.*, \([0-9]*\) steps.*/\1/'; }
# steps taken and rejected, as `N (R rejected)`
steps_rejected() { sed 's/.*, \([0-9]*\) steps (\([0-9]*\) rejected).*/\1 (\2 rejected)/'; }
# the share of the steps each step rule set (`steps set by:`)
set_by() { sed 's/.*steps set by: //'; }
# factorisations, reused-factor CG solves and their CG iterations, as `F S I`
solver_counts() { sed 's/.*factorisations \([0-9]*\), reused-factor CG solves \([0-9]*\) (\([0-9]*\) iterations[,)].*/\1 \2 \3/'; }
# The `done:` line of one run of oobleck-shear BIN ($1), one thread (a build before
# threads has no flag and one thread), over strain WINDOW ($3) from the warmed state
# $WORK/warm-STATE/final.h5 (STATE $2; scripts/bench_ab.sh makes them), in $WORK/run; the
# scene's arguments follow. Needs WORK.
window_run() {
  local bin=$1 state=$2 window=$3
  shift 3
  local threads=()
  if "$bin" --help 2>/dev/null | grep -q -- --threads; then threads=(--threads 1); fi
  "$bin" "${threads[@]}" --packing "$WORK/warm-$state/final.h5" --allow-overlap --out "$WORK/run" --force "$@" \
    --set time.strain="$window" --set output.series_interval="$window" --set output.frame_interval=0 | grep '^done'
}
# The tolerances of the scaling and thread benchmarks: the calibrated pair of N = 500 with
# friction (oobleck::calibration::FRICTIONAL), without the step tolerance's scaling with the
# size that the defaults carry beyond N = 500, so that these runs measure the code at the
# same settings, and with the same bits, as before that scaling (BENCHMARKS.md,
# "Tolerances by size").
LARGE_N_TOLERANCES=(--set time.tolerance=1e-4 --set solver.reuse_tol=3e-4)
# The warmed state of the scaling and thread benchmarks at N = $1 over strain $2 (phi 0.50
# from `oobleck-pack --seed 1`, the subdomain solver, one thread: the bits do not depend on
# the count), made in $WORK unless it is there: $WORK/scal-warm-$1/final.h5. Needs BIN, WORK.
scal_warm() {
  local n=$1 warm=$2
  [ -f "$WORK/shear-pack-$n.h5" ] || "$BIN/oobleck-pack" --n "$n" --phi 0.50 --seed 1 -o "$WORK/shear-pack-$n.h5" > /dev/null
  if [ ! -f "$WORK/scal-warm-$n/final.h5" ] || [ "$(cat "$WORK/scal-warm-$n/strain.txt" 2>/dev/null)" != "$warm" ]; then
    rm -rf "$WORK/scal-warm-$n"
    "$BIN/oobleck-shear" --threads 1 --packing "$WORK/shear-pack-$n.h5" --out "$WORK/scal-warm-$n" --set time.strain="$warm" \
      --set output.series_interval="$warm" --set output.frame_interval=0 --set solver.method=subdomains "${LARGE_N_TOLERANCES[@]}" --quiet
    echo "$warm" > "$WORK/scal-warm-$n/strain.txt"
  fi
}
# The settings of the thread benchmarks (bench_threads.sh, bench_side_by_side.sh: the same
# runs): the binaries in BIN ($1), REPEATS rounds, the sizes SIZES, a window of strain
# STRAIN from the warmed state of `scal_warm` at strain WARM, all in WORK (made here).
thread_bench_settings() {
  BIN=$1
  REPEATS=${REPEATS:-3}
  WORK=${WORK:-bench-out}
  SIZES=${SIZES:-"8000 32000"}
  STRAIN=${STRAIN:-0.03}
  WARM=0.05
  mkdir -p "$WORK"
}
