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
# The warmed state of the scaling and thread benchmarks at N = $1 over strain $2 (phi 0.50
# from `oobleck-pack --seed 1`, the subdomain solver, one thread: the bits do not depend on
# the count), made in $WORK unless it is there: $WORK/scal-warm-$1/final.h5. Needs BIN, WORK.
scal_warm() {
  local n=$1 warm=$2
  [ -f "$WORK/shear-pack-$n.h5" ] || "$BIN/oobleck-pack" --n "$n" --phi 0.50 --seed 1 -o "$WORK/shear-pack-$n.h5" > /dev/null
  if [ ! -f "$WORK/scal-warm-$n/final.h5" ] || [ "$(cat "$WORK/scal-warm-$n/strain.txt" 2>/dev/null)" != "$warm" ]; then
    rm -rf "$WORK/scal-warm-$n"
    "$BIN/oobleck-shear" --threads 1 --packing "$WORK/shear-pack-$n.h5" --out "$WORK/scal-warm-$n" --set time.strain="$warm" \
      --set output.series_interval="$warm" --set output.frame_interval=0 --set solver.method=subdomains --quiet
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
