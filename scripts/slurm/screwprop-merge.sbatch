#!/bin/bash
# Joins the shard folders of scripts/slurm/screwprop-array.sbatch into what one unsharded run gives.
# SCREWPROP_BIN overrides the program (default build/release/bin/screwprop, relative to the submit folder).
#SBATCH --job-name=screwprop-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:20:00
set -euo pipefail
shards=${1:?usage: screwprop-merge.sbatch SHARDS_DIR OUT}
out=${2:?usage: screwprop-merge.sbatch SHARDS_DIR OUT}
exec "${SCREWPROP_BIN:-build/release/bin/screwprop}" merge "$shards"/shard-* --out "$out"
