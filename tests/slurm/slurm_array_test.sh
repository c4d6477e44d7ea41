#!/usr/bin/env bash
# Integration test on a real Slurm: starts a one-node cluster on this machine (munged,
# slurmctld, slurmd; this host the only node, proctrack/linuxproc, no cgroups), submits the smoke
# campaign with the shipped data/slurm/submit (a 3-task job array and a merge job after it),
# compares the merged datasets bit for bit with a single local run, then submits a campaign whose
# jobs fail and checks that the merge still runs, reports them and exits 4. Stops the daemons it
# started. If a daemon cannot start, the test fails with that daemon's own error.
#   tests/slurm/slurm_array_test.sh UAVSEC_BINARY SOURCE_DIR
set -euo pipefail
uavsec=$(realpath "$1")
source_dir=$(realpath "$2")
work=$(mktemp -d /tmp/uavsec-slurm.XXXXXX)
host=$(hostname -s)
conf=$work/slurm.conf
export SLURM_CONF=$conf
started_munge=0

fail() {
  echo "slurm test: FAILED: $*" >&2
  for log in "$work"/munged.log "$work"/slurmctld.log "$work"/slurmd.log; do
    [[ -s $log ]] && { echo "---- $log (last lines)" >&2; tail -n 25 "$log" >&2; }
  done
  exit 1
}

cleanup() {
  scontrol shutdown >/dev/null 2>&1 || true
  for pidfile in "$work"/slurmd.pid "$work"/slurmctld.pid; do
    [[ -f $pidfile ]] && kill "$(cat "$pidfile")" 2>/dev/null || true
  done
  if [[ $started_munge == 1 && -f $work/munged.pid ]]; then kill "$(cat "$work"/munged.pid)" 2>/dev/null || true; fi
  sleep 1
  rm -rf "$work"
}
trap cleanup EXIT

for tool in munged slurmctld slurmd sbatch sinfo scontrol; do
  command -v "$tool" >/dev/null || fail "$tool is not installed (scripts/install-deps installs it)"
done

# munge: the authentication every Slurm daemon and client needs.
mkdir -p "$work"/munge /run/munge
if ! munge -n </dev/null >/dev/null 2>&1; then
  [[ -s /etc/munge/munge.key ]] || fail "no /etc/munge/munge.key"
  munged --force --pid-file="$work"/munged.pid --log-file="$work"/munged.log \
    --seed-file="$work"/munge/seed 2>>"$work"/munged.log || fail "munged did not start"
  started_munge=1
  for _ in $(seq 50); do munge -n </dev/null >/dev/null 2>&1 && break; sleep 0.1; done
  munge -n </dev/null >/dev/null 2>&1 || fail "munged is not answering"
fi

mkdir -p "$work"/state "$work"/spool
cat >"$conf" <<CONF
ClusterName=uavsectest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SwitchType=switch/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmctldPort=16817
SlurmdPort=16818
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmdSpoolDir=$work/spool
StateSaveLocation=$work/state
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=4096 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -f "$conf" -i || fail "slurmctld did not start"
slurmd -f "$conf" || fail "slurmd did not start"
for _ in $(seq 100); do
  state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
  [[ $state == idle* ]] && break
  sleep 0.3
done
[[ ${state:-} == idle* ]] || fail "the node did not become idle (state '${state:-none}')"
echo "slurm test: one-node cluster up (node $host idle)"

# The campaign through the shipped submit script: a 3-task array (at most 2 at once) and the merge
# job queued after it; --wait returns the merge job's exit code.
campaign=$source_dir/data/campaigns/smoke.ini
out=$work/campaign
(cd "$work" && UAVSEC=$uavsec "$source_dir/data/slurm/submit" "$campaign" "$out" --shards 3 --throttle 2 \
  --time 00:10:00 --mem 500 --cpus 1 --results "$work/slurm.h5" --wait) \
  || { cat "$out"/logs/*.log >&2 || true; fail "the submitted campaign failed"; }
echo "slurm test: job array and merge job finished"
ls "$out"/logs/array-*_1.log "$out"/logs/array-*_2.log "$out"/logs/array-*_3.log >/dev/null \
  || fail "the array tasks did not log into $out/logs"
grep -q "merged" "$out"/logs/merge-*.log || fail "the merge job's log does not report the merge"
[[ -s $work/slurm-compare.csv ]] || fail "the merge job did not write the comparison CSV"

# The campaign as a job array with the shipped sbatch script. A stepped array (tasks 1, 3, 5)
# must still run shards 1/3, 2/3 and 3/3, all at once into one directory.
out=$work/stepped
UAVSEC=$uavsec sbatch --wait --array=1-5:2 --chdir="$work" --output="$work/array-%a.log" \
  --export=ALL,UAVSEC="$uavsec" "$source_dir/data/slurm/campaign.sbatch" "$campaign" "$out" \
  || { cat "$work"/array-*.log >&2 || true; fail "the job array failed"; }
echo "slurm test: stepped job array finished"
grep -h "shard" "$work"/array-*.log || true
for k in 1 2 3; do
  grep -q "shard $k/3" "$work"/array-*.log || fail "no array task ran shard $k/3"
done
"$uavsec" campaign merge "$out" --out "$work/stepped.h5" --quiet || fail "merging the stepped array's shards failed"

"$uavsec" campaign run "$campaign" --out "$work/local" --quiet || fail "the local run failed"
"$uavsec" campaign merge "$work/local" --out "$work/local.h5" --quiet || fail "merging the local run failed"
/usr/bin/python3 "$source_dir/tests/slurm/compare_datasets.py" "$work/slurm.h5" "$work/local.h5" \
  || fail "the Slurm array's merged results differ from a local run"
/usr/bin/python3 "$source_dir/tests/slurm/compare_datasets.py" "$work/stepped.h5" "$work/local.h5" \
  || fail "the stepped Slurm array's merged results differ from a local run"
echo "slurm test: the array's merged results equal a local run"

# A campaign with failing jobs (one BCD iteration cannot meet the stopping test): the array tasks
# exit 4 and Slurm marks them FAILED, yet the merge job runs (afterany), lists the failed jobs and
# exits 4 itself.
sed -e 's/^flights = .*/flights = 0\nmax_iterations = 1/' -e 's/^replications = .*/replications = 1/' \
  -e "s#^scenario = .*#scenario = $source_dir/data/scenarios/paper.ini#" "$campaign" >"$work/failing.ini"
status=0
(cd "$work" && UAVSEC=$uavsec "$source_dir/data/slurm/submit" "$work/failing.ini" "$work/failing" \
  --shards 2 --time 00:10:00 --mem 500 --wait) || status=$?
[[ $status == 4 ]] || { cat "$work"/failing/logs/*.log >&2 || true; fail "the merge job exited $status, expected 4"; }
failed_in_tasks=$(grep -h "^campaign: failed: " "$work"/failing/logs/array-*.log | wc -l)
failed_in_merge=$(grep -h "^merge: job [0-9]* failed: " "$work"/failing/logs/merge-*.log | wc -l)
[[ $failed_in_tasks -ge 1 ]] || fail "no job failed in the failing campaign"
[[ $failed_in_merge == "$failed_in_tasks" ]] \
  || fail "the merge job reports $failed_in_merge failed jobs, the array tasks $failed_in_tasks"
[[ -s $work/failing.h5 ]] || fail "the merge job wrote no merged file"
echo "slurm test: failing campaign: $failed_in_tasks failed jobs reported by the tasks and by the merge job (exit 4)"
echo "slurm test: 1 passed, 0 failed"
