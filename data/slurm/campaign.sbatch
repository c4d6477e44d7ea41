#!/bin/bash
# Runs a uavsec campaign as a Slurm job array: every array task runs a fixed shard of the job
# list (uavsec reads SLURM_ARRAY_TASK_ID / _COUNT / _MIN / _MAX / _STEP; any range MIN-MAX[:STEP]
# works, a list such as --array=1,4,6 is refused), so no coordinator is needed. All tasks write
# to the same campaign directory; re-submitting resumes.
#
#   sbatch --array=1-8 data/slurm/campaign.sbatch data/campaigns/paper.ini results/paper
#   # when the array has finished:
#   build/apps/uavsec campaign merge results/paper --out results/paper.h5
#
# Environment: UAVSEC (path of the uavsec binary, default build/apps/uavsec), UAVSEC_THREADS
# (jobs in parallel per task, default SLURM_CPUS_PER_TASK or 1).
# On a cluster whose nodes have different CPUs, each node runs its widest kernel build (recorded
# per job as kernel_isa; results agree to rounding). For bit-identical results on every node, pin
# the build all nodes have in the campaign file: [campaign] kernel_isa = avx2.
#SBATCH --job-name=uavsec-campaign
#SBATCH --output=uavsec-%A_%a.log
#SBATCH --cpus-per-task=1
set -euo pipefail
campaign=${1:?usage: sbatch --array=1-M campaign.sbatch CAMPAIGN.ini OUT_DIR}
out=${2:?usage: sbatch --array=1-M campaign.sbatch CAMPAIGN.ini OUT_DIR}
uavsec=${UAVSEC:-build/apps/uavsec}
threads=${UAVSEC_THREADS:-${SLURM_CPUS_PER_TASK:-1}}
exec "$uavsec" campaign run "$campaign" --out "$out" --threads "$threads"
