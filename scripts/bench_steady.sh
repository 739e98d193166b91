#!/usr/bin/env bash
# Cost growth from N = 500 to 32,000 in steady shear (issue 7's bound), phi = 0.50
# frictionless at the defaults. The N = 500 cost of one trajectory varies by +-10 % from
# one strain window to the next (its steps per strain follow its few fastest particles),
# so it is averaged over SEEDS independent packings and a window of strain 2 each; the
# N = 32,000 run averages over its own particles. Every state is first sheared to strain
# WARM (about 15 CPU minutes at N = 32,000 for the default 1.55; kept in WORK and reused).
# Then ROUNDS interleaved rounds: each N = 500 state over strain 2, then N = 32,000 over
# strain 0.04. Prints per round the CPU s and steps per unit strain and the ratio per
# particle. Usage: scripts/bench_steady.sh target/release
set -euo pipefail
BIN=${1:-target/release}
ROUNDS=${ROUNDS:-3}
SEEDS=${SEEDS:-"1 2 3 4"}
WARM=${WARM:-1.55}
WORK=${WORK:-bench-out/steady}
mkdir -p "$WORK"
# CPU s and steps per unit strain of a run directory over strain $2 (its series' last row)
cost() { python3 - "$1" "$2" <<'EOF'
import sys, pyarrow.parquet as pq
t = pq.read_table(sys.argv[1] + "/series.parquet")
w = float(sys.argv[2])
print("%.3f %d" % (t.column("cpu_s").to_pylist()[-1] / w, round(t.column("steps").to_pylist()[-1] / w)))
EOF
}
warm() { # $1 N, $2 seed
  local dir="$WORK/warm-$1-$2"
  if [ ! -f "$dir/final.h5" ] || [ "$(cat "$dir/strain.txt" 2>/dev/null)" != "$WARM" ]; then
    rm -rf "$dir"
    "$BIN/oobleck-pack" --n "$1" --phi 0.50 --seed "$2" -o "$WORK/pack-$1-$2.h5" > /dev/null
    "$BIN/oobleck-shear" --threads 1 --quiet --packing "$WORK/pack-$1-$2.h5" --out "$dir" --set time.strain="$WARM" \
      --set output.series_interval=0.05 --set output.frame_interval=0
    echo "$WARM" > "$dir/strain.txt"
  fi
}
for s in $SEEDS; do warm 500 "$s"; done
warm 32000 1
run() { # $1 state dir, $2 strain, $3 series interval
  rm -rf "$WORK/run"
  "$BIN/oobleck-shear" --threads 1 --quiet --packing "$1/final.h5" --out "$WORK/run" --set time.strain="$2" \
    --set output.series_interval="$3" --set output.frame_interval=0 > /dev/null
  cost "$WORK/run" "$2"
}
echo "| round | N = 500: CPU s / steps per unit strain, each packing | N = 32,000 | ratio per particle |"
echo "|---|---|---|---|"
for r in $(seq "$ROUNDS"); do
  small=(); cells=""
  for s in $SEEDS; do
    c=$(run "$WORK/warm-500-$s" 2 0.5); small+=("${c% *}"); cells="$cells ${c% *} / ${c#* };"
  done
  c=$(run "$WORK/warm-32000-1" 0.04 0.01)
  ratio=$(printf '%s\n' "${small[@]}" | awk -v big="${c% *}" '{s += $1} END {printf "%.2f", (big / 64) / (s / NR)}')
  echo "| $r |${cells%;} | ${c% *} / ${c#* } | $ratio |"
done
