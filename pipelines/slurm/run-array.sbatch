#!/usr/bin/env bash
# One oobleck-shear run per array task, requeued and resumed until it is done.
#
#   sbatch --array=0-$(( $(grep -vc '^#' runs.tsv) - 1 )) pipelines/slurm/run-array.sbatch runs.tsv
#
# runs.tsv: one run per line, tab-separated: OUT_DIR SCENE PACKING [--set k=v ...]
# (lines starting with # are skipped). Five minutes before the time limit Slurm sends
# SIGTERM to this script (--signal=B:TERM@300), which passes it to oobleck-shear: the run
# finishes its series interval, writes a checkpoint and exits with 143; the script then
# requeues its task, and the requeued task resumes from the checkpoint (--resume). A task
# whose run is complete (final.h5) does nothing. Make the time limit longer than one series
# interval of the run plus the 300 s margin.
#SBATCH --job-name=oobleck
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --signal=B:TERM@300
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=slurm-%A_%a.out
set -uo pipefail

LIST=${1:?usage: run-array.sbatch RUN_LIST}
BIN=${OOBLECK_BIN:-target/release}
TASK=${SLURM_ARRAY_TASK_ID:?not an array task (sbatch --array=...)}
LINE=$(grep -v '^#' "$LIST" | sed -n "$((TASK + 1))p")
[ -n "$LINE" ] || { echo "task $TASK: no line $((TASK + 1)) in $LIST" >&2; exit 2; }
IFS=$'\t' read -r OUT SCENE PACKING EXTRA <<< "$LINE"

if [ -f "$OUT/final.h5" ]; then
  echo "task $TASK: $OUT is complete"
  exit 0
fi
if [ -s "$OUT/checkpoint.toml" ]; then
  cmd=("$BIN/oobleck-shear" --resume "$OUT" --quiet)
else
  # --force: a run stopped before its first checkpoint starts again from its packing
  # shellcheck disable=SC2086
  cmd=("$BIN/oobleck-shear" --scene "$SCENE" --packing "$PACKING" --out "$OUT" --force --quiet $EXTRA)
fi

stopping=
trap 'stopping=1; kill -TERM "$pid" 2>/dev/null' TERM INT
"${cmd[@]}" &
pid=$!
wait "$pid"; rc=$?
while kill -0 "$pid" 2>/dev/null; do wait "$pid"; rc=$?; done  # wait returns early on a trapped signal

if [ -n "$stopping" ] && { [ "$rc" -eq 143 ] || [ "$rc" -eq 0 ]; }; then
  if [ -f "$OUT/final.h5" ]; then
    echo "task $TASK: $OUT completed while stopping"
  else
    echo "task $TASK: stopped at a checkpoint of $OUT; requeued"
    scontrol requeue "${SLURM_ARRAY_JOB_ID}_${TASK}"
  fi
  exit 0
fi
exit "$rc"
