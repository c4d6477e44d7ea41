#!/bin/bash
# The merge step of a uavsec campaign on Slurm, queued by data/slurm/submit with
# --dependency=afterany on the array, so it runs even when array tasks failed (a task whose jobs
# failed exits 4, which Slurm marks FAILED). It merges every shard, prints the failed and missing
# jobs, writes the comparison as CSV beside the merged file, and exits with uavsec merge's code
# (0 complete, 4 jobs failed or missing, 2/3 input or file errors), so the job's state says it;
# after a complete merge, compare's code (2: nothing to compare, 3: file error).
#SBATCH --job-name=uavsec-merge
#SBATCH --time=00:30:00
#SBATCH --mem=2G
#SBATCH --cpus-per-task=1
set -uo pipefail
out=${1:?usage: merge.sbatch CAMPAIGN_DIR RESULTS.h5}
results=${2:?usage: merge.sbatch CAMPAIGN_DIR RESULTS.h5}
uavsec=${UAVSEC:-build/apps/uavsec}
"$uavsec" campaign merge "$out" --out "$results"
status=$?
echo "merge: uavsec campaign merge exited $status"
if [[ $status -eq 0 || $status -eq 4 ]]; then
  "$uavsec" campaign compare "$results" --csv "${results%.h5}-compare.csv" || {
    compared=$?
    if [[ $status -eq 0 ]]; then status=$compared; fi
  }
fi
exit "$status"
