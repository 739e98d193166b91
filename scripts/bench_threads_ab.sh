#!/usr/bin/env bash
# Threads A/B (issue 22): wall and CPU time of a window of strain 0.03 at N with --threads 1
# and --threads 2, for each of the oobleck-shear binaries given, all interleaved (for each
# repeat: each binary, 1 then 2 threads) so that the machine's drift hits them alike. Starts
# from the warmed state of scripts/bench_threads.sh in WORK (run that first). Prints, per
# binary, the medians, the ratio of the median walls and the median of the repeats' ratios.
# Usage: scripts/bench_threads_ab.sh N REPEATS BIN1 [BIN2 ...]  (BINk: an oobleck-shear)
set -euo pipefail
n=${1:?usage: bench_threads_ab.sh N REPEATS BIN...}; rep=${2:?}; shift 2
WORK=${WORK:-bench-out}
source "$(dirname "$0")/bench_lib.sh"
[ -f "$WORK/scal-warm-$n/final.h5" ] || { echo "no warmed state $WORK/scal-warm-$n/final.h5: run scripts/bench_threads.sh first" >&2; exit 2; }
log=$(mktemp)
for _ in $(seq "$rep"); do for b in "$@"; do for t in 1 2; do
  rm -rf "$WORK/ab-run"
  "$b" --threads "$t" --quiet --packing "$WORK/scal-warm-$n/final.h5" --out "$WORK/ab-run" "${LARGE_N_TOLERANCES[@]}" --set time.strain=0.03 \
    --set output.series_interval=0.03 --set output.frame_interval=0 > /dev/null
  python3 - "$WORK/ab-run" "$b" "$t" >> "$log" <<'PY'
import sys, pyarrow.parquet as pq
t = pq.read_table(sys.argv[1] + "/series.parquet")
print(sys.argv[2], sys.argv[3], t.column("wall_s").to_pylist()[-1], t.column("cpu_s").to_pylist()[-1])
PY
done; done; done
python3 - "$log" <<'PY'
import sys, statistics, collections
d = collections.defaultdict(list)
order = []
for line in open(sys.argv[1]):
    b, t, w, c = line.split()
    if b not in order:
        order.append(b)
    d[(b, t)].append((float(w), float(c)))
for b in order:
    one, two = d[(b, "1")], d[(b, "2")]
    w1, w2 = statistics.median(x[0] for x in one), statistics.median(x[0] for x in two)
    c1, c2 = statistics.median(x[1] for x in one), statistics.median(x[1] for x in two)
    pairs = [y[0] / x[0] for x, y in zip(one, two)]
    print(f"{b}: 1 thread wall {w1:.2f} s, CPU {c1:.2f} s | 2 threads wall {w2:.2f} s, CPU {c2:.2f} s | "
          f"wall 2/1 {w2 / w1:.3f}, median of the repeats' ratios {statistics.median(pairs):.3f} ({' '.join('%.2f' % r for r in pairs)})")
PY
rm -f "$log"
