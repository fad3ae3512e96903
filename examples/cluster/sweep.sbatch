#!/bin/bash
# One shard of an eostab sweep per Slurm array task (docs/sweeps.md):
#   sbatch --array=0-15 --wait examples/cluster/sweep.sbatch SWEEP.toml SHARDS_DIR
#   eostab merge SHARDS_DIR/* --out results/NAME
# Task I of an array 0..N-1 runs --shard I/N (N = the array's task count), so the
# shard count is set in one place, --array. --resume lets a requeued or
# preempted task continue where it stopped. `eostab` must be on the PATH.
#SBATCH --job-name=eostab-sweep
#SBATCH --array=0-15
#SBATCH --cpus-per-task=8
#SBATCH --time=00:30:00
#SBATCH --requeue
set -euo pipefail
usage="usage: sbatch [--array=0-N] sweep.sbatch SWEEP.toml SHARDS_DIR"
sweep=${1:?$usage}
shards=${2:?$usage}
eostab sweep "$sweep" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --out "$shards/$SLURM_ARRAY_TASK_ID" --no-figures --resume
