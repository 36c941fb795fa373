#!/bin/bash
# One shard of a screwprop batch per array task. Submit from the repository root after building:
#   sbatch --array=1-16 scripts/slurm/screwprop-array.sbatch problems/maarco.batch.yaml results/batch-shards
#   sbatch --dependency=afterany:<array job id> scripts/slurm/screwprop-merge.sbatch results/batch-shards results/batch
# afterany, not afterok: a shard whose cases all ran but one failed exits 3 (its failures are recorded rows), and
# under afterok the merge would then wait for ever. The merge is the judge: it refuses, naming the shard, when a
# shard is missing or incomplete (a cancelled or killed task), and exits 0 when every shard is whole.
# A task that is preempted or killed loses no finished case: resubmitting the same array resumes each shard.
# One task alone can be resubmitted too, given the shard count (task 3 of 16):
#   sbatch --array=3 scripts/slurm/screwprop-array.sbatch problems/maarco.batch.yaml results/batch-shards 16
# SCREWPROP_BIN overrides the program (default build/release/bin/screwprop, relative to the submit folder).
#SBATCH --job-name=screwprop
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
manifest=${1:?usage: screwprop-array.sbatch MANIFEST SHARDS_DIR [SHARD_COUNT]}
shards=${2:?usage: screwprop-array.sbatch MANIFEST SHARDS_DIR [SHARD_COUNT]}
k=${SLURM_ARRAY_TASK_ID:?run this with sbatch --array=1-N}
n=${3:-${SLURM_ARRAY_TASK_COUNT:?run this with sbatch --array=1-N}}
exec "${SCREWPROP_BIN:-build/release/bin/screwprop}" batch "$manifest" -j "${SLURM_CPUS_PER_TASK:-1}" \
  --shard "$k/$n" --out "$shards/shard-$k" --resume
