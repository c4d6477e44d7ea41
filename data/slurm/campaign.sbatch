#!/bin/bash
# One array task of a uavsec campaign: runs a fixed shard of the job list (uavsec reads
# SLURM_ARRAY_TASK_ID / _COUNT / _MIN / _MAX / _STEP; any range MIN-MAX[:STEP] works, a list such
# as --array=1,4,6 is refused), so no coordinator is needed. All tasks write to the same campaign
# directory; re-submitting resumes. Submit it with data/slurm/submit, which also queues the merge
# (data/slurm/merge.sbatch) to run after every task, failed or not.
#
# The #SBATCH lines are defaults; submit's options (or sbatch's own) override them:
#   --time     wall-clock limit per task; a task killed by it loses only its jobs in flight
#   --mem      memory per task (a job needs O(slots x threads) memory, never O(samples))
#   --cpus-per-task  jobs run in parallel in a task (UAVSEC_THREADS, default this value)
# Environment: UAVSEC (the uavsec binary, default build/apps/uavsec). On NFS or Lustre, HDF5's
# file locking can fail ("unable to lock file"): export HDF5_USE_FILE_LOCKING=FALSE (uavsec writes
# every file under a temporary name and renames it, so it does not rely on those locks).
# On a cluster whose nodes have different CPUs, each node runs its widest kernel build (recorded
# per job as kernel_isa; results agree to rounding). For bit-identical results on every node, pin
# the build all nodes have in the campaign file: [campaign] kernel_isa = avx2.
#SBATCH --job-name=uavsec-campaign
#SBATCH --time=04:00:00
#SBATCH --mem=2G
#SBATCH --cpus-per-task=1
set -euo pipefail
campaign=${1:?usage: campaign.sbatch CAMPAIGN.ini OUT_DIR}
out=${2:?usage: campaign.sbatch CAMPAIGN.ini OUT_DIR}
uavsec=${UAVSEC:-build/apps/uavsec}
threads=${UAVSEC_THREADS:-${SLURM_CPUS_PER_TASK:-1}}
exec "$uavsec" campaign run "$campaign" --out "$out" --threads "$threads"
