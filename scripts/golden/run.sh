#!/usr/bin/env bash
# Golden runs: five short runs (frictionless, frictional, stress control, Brownian, the
# LF-DEM model) at N = 64, then a digest of every number they wrote (scripts/golden/digest.py,
# provenance aside). A change that must not alter results (a refactoring) keeps the digest:
#   bash scripts/golden/run.sh target/debug /tmp/golden > after.txt && diff scripts/golden/digests.txt after.txt
# The digest depends on the CPU's floating-point paths (faer dispatches on AVX2/AVX-512):
# compare digests made on the same machine.
set -euo pipefail
BIN=${1:-target/debug}
OUT=${2:-/tmp/oobleck-golden}
HERE=$(cd "$(dirname "$0")" && pwd)
rm -rf "$OUT" && mkdir -p "$OUT"
"$BIN/oobleck-pack" --n 64 --phi 0.50 --seed 3 -o "$OUT/pack.h5" > /dev/null
for scene in frictionless frictional stress brownian lfdem; do
  "$BIN/oobleck-shear" --scene "$HERE/$scene.toml" --packing "$OUT/pack.h5" --out "$OUT/$scene" --quiet
done
python3 "$HERE/digest.py" "$OUT"
