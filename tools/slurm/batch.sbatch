#!/bin/bash
# A hexcycle batch as a SLURM array job: each array task meshes one shard of the models (hexcycle
# reads its shard from SLURM_ARRAY_TASK_ID / _MIN / _STEP / _COUNT), with --resume so that a task
# cut off by its time limit and submitted again goes on where it stopped; the first task submits
# the merge of the shard summaries into OUT/batch.json, to run once every task has ended.
#
#   sbatch --array=1-8 tools/slurm/batch.sbatch OUT INPUT... [batch options: --size H, --job J, --time-limit S, ...]
#   sbatch tools/slurm/batch.sbatch --merge OUT        (the merge alone, also what the first task submits)
#
# Environment: HEXCYCLE (the executable, default `hexcycle` on PATH), HEXCYCLE_NO_MERGE_JOB=1 to
# submit no merge job. -j is the task's CPU count (SLURM_CPUS_PER_TASK, default 1).
# Without SLURM, the same by hand: SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=3 bash tools/slurm/batch.sbatch OUT INPUT...
#SBATCH --job-name=hexcycle-batch
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=hexcycle-batch-%A_%a.log
set -u
HEXCYCLE=${HEXCYCLE:-hexcycle}

if [ "${1:-}" = "--merge" ]; then
  [ $# -eq 2 ] || { echo "usage: batch.sbatch --merge OUT" >&2; exit 2; }
  exec "$HEXCYCLE" batch --merge "$2"
fi
if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=1-N batch.sbatch OUT INPUT... [batch options]" >&2
  exit 2
fi
OUT=$1
shift

# The first task submits the merge, to start when every task of the array has ended (afterany:
# also after failed or timed-out tasks, whose models the summaries list).
if [ -n "${SLURM_ARRAY_JOB_ID:-}" ] && [ "${SLURM_ARRAY_TASK_ID:-}" = "${SLURM_ARRAY_TASK_MIN:-1}" ] &&
   [ -z "${HEXCYCLE_NO_MERGE_JOB:-}" ] && command -v sbatch > /dev/null; then
  sbatch --dependency="afterany:${SLURM_ARRAY_JOB_ID}" --job-name=hexcycle-merge --cpus-per-task=1 --time=00:10:00 \
    --output="hexcycle-merge-%j.log" --export=ALL "$0" --merge "$OUT"
fi

exec "$HEXCYCLE" batch "$@" -o "$OUT" -j "${SLURM_CPUS_PER_TASK:-1}" --resume
