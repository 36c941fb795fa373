#!/bin/bash
# The DEM campaign (docs/dem.md) as Slurm arrays: one engine run per array task, the beds first, then every
# test that restarts from them. Submit from the repository root (a shared file system holds results/dem and
# the scratch folder .dem-work with the beds' restart files):
#   n=$(/usr/bin/python3 scripts/dem/run_campaign.py --stage beds --count)
#   beds=$(sbatch --parsable --array=0-$((n - 1)) scripts/slurm/dem-array.sbatch beds)
#   n=$(/usr/bin/python3 scripts/dem/run_campaign.py --stage tests --count)
#   tests=$(sbatch --parsable --dependency=afterok:$beds --array=0-$((n - 1)) scripts/slurm/dem-array.sbatch tests)
#   sbatch --dependency=afterany:$tests --wrap "/usr/bin/python3 scripts/dem/analyse.py"
# A finished run is skipped, so resubmitting an array after a preemption resumes it. CAMPAIGN overrides the
# campaign file (default problems/dem/campaign.yaml): a cluster runs a larger campaign without new code.
#SBATCH --job-name=screwprop-dem
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --output=slurm-dem-%A_%a.out
set -euo pipefail
stage=${1:?usage: dem-array.sbatch beds|tests}
k=${SLURM_ARRAY_TASK_ID:?run this with sbatch --array=0-N}
exec /usr/bin/python3 scripts/dem/run_campaign.py "${CAMPAIGN:-problems/dem/campaign.yaml}" --stage "$stage" \
  --task "$k" --no-report
