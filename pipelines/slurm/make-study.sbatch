#!/usr/bin/env bash
# A whole make study inside one allocation, one simulation per core, requeued and resumed
# until it is done:
#
#   sbatch --cpus-per-task=32 pipelines/slurm/make-study.sbatch check-scenes
#
# Make runs `-j` simulations side by side, each on one thread (the studies' default).
# Five minutes before the time limit Slurm sends SIGTERM to this script
# (--signal=B:TERM@300), which passes it to make and its runs: every oobleck-shear
# finishes its series interval, writes a checkpoint and exits; the script then requeues
# the job, and make, started again, resumes each unfinished run from its checkpoint (the
# rules of pipelines/common.mk do) and reruns nothing that is done.
#SBATCH --job-name=oobleck-study
#SBATCH --cpus-per-task=16
#SBATCH --time=24:00:00
#SBATCH --signal=B:TERM@300
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=slurm-%j.out
set -uo pipefail

TARGET=${1:?usage: make-study.sbatch MAKE_TARGET [VAR=value ...]}
shift
JOBS=${SLURM_CPUS_PER_TASK:-1}

stopping=
# make and its runs in a process group of their own, so one kill reaches them all
trap 'stopping=1; kill -TERM -- "-$pid" 2>/dev/null' TERM INT
setsid make -j "$JOBS" "$TARGET" "$@" &
pid=$!
wait "$pid"; rc=$?
while kill -0 "$pid" 2>/dev/null; do wait "$pid"; rc=$?; done  # wait returns early on a trapped signal

if [ -n "$stopping" ]; then
  echo "stopped at the runs' checkpoints; requeued"
  scontrol requeue "$SLURM_JOB_ID"
  exit 0
fi
exit "$rc"
