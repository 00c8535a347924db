#!/usr/bin/env bash
# A kedsweep sweep as a Slurm job array: array task I runs shard I of N into one shared
# output directory. The dataset is complete when every shard is done; there is no merge
# step (readers glob OUT/cases/*.parquet).
#
#   sbatch --array=0-3 scripts/slurm/sweep.sbatch STUDY.toml OUT 4
#
# Arguments: the study file, the shared output directory (on a file system every node
# sees), and N, the number of shards (default: the size of the array, $SLURM_ARRAY_TASK_COUNT).
# Give N explicitly when you resubmit a subset: `kedsweep status OUT` prints which shards
# have missing cases, e.g. `resubmit: --array=1,3`, and
#
#   sbatch --array=1,3 scripts/slurm/sweep.sbatch STUDY.toml OUT 4
#
# runs just those (every task uses --resume, so finished cases are never redone).
# Arguments after N go to `kedsweep run`: `status` prints the line that also retries the
# failed or timed-out cases, e.g.
#
#   sbatch --array=0,2 scripts/slurm/sweep.sbatch OUT/study.toml OUT 4 --retry failed,timeout
#
# Time limits: at --time Slurm sends SIGTERM and, KillWait (30 s) later, SIGKILL. kedsweep
# stops cleanly on SIGTERM within a second or two (finished cases written, running ones
# cut and left for --resume), so resubmitting the shards `status` lists completes the
# run. A per-case limit keeps one slow case from holding a task: `--case-timeout 600`.
#
# Array size: Slurm caps an array's indices at MaxArraySize − 1 (`scontrol show config |
# grep MaxArraySize`, often 1001). A sweep needs no more shards than that: each shard
# runs its cases in parallel on the task's CPUs, so pick N for the node count, not the
# case count.
#
# Logs: one file per array task, kedsweep-<job>_<task>.out (%A_%a), with a progress line
# every few seconds and a summary. Set KEDSWEEP to the binary if it is not on PATH.
#SBATCH --job-name=kedsweep
#SBATCH --output=kedsweep-%A_%a.out
#SBATCH --cpus-per-task=2
#SBATCH --time=12:00:00
set -euo pipefail
study=${1:?usage: sbatch --array=0-(N-1) sweep.sbatch STUDY.toml OUT [N]}
out=${2:?usage: sbatch --array=0-(N-1) sweep.sbatch STUDY.toml OUT [N]}
shards=${3:-${SLURM_ARRAY_TASK_COUNT:?not an array task: submit with --array}}
shift $(( $# < 3 ? $# : 3 ))
kedsweep=${KEDSWEEP:-kedsweep}
echo "kedsweep shard ${SLURM_ARRAY_TASK_ID}/${shards} of ${study} on $(hostname) → ${out}"
exec "$kedsweep" run "$study" --out "$out" \
  --shard "${SLURM_ARRAY_TASK_ID}/${shards}" --resume --quiet \
  --threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
