#!/usr/bin/env bash
# issue 20: `imacatch sweep --slurm` on a real single-node Slurm 22.05 (slurm_cluster.sh), against
# the independent truth of the same sweep run locally:
#   1. 20 trials in 4 shards (at most 2 at once): the merge job's summary.json, trials.csv and
#      sweep.json equal the local sweep's byte for byte; the failure-report job is cancelled.
#   2. resume: shard 1's output deleted, the same command resubmits shard 1 only (shard 0's
#      timing.json, which holds wall times, is unchanged) and the outputs are equal again.
#   3. fault: submitting to the same folder while its jobs are queued is refused; shard 2
#      cancelled (scancel) before it runs: the afterok merge is cancelled, the afternotok merge
#      exits 3 naming shard 2 and its log, and writes no summary.json.
# Usage: test_slurm_sweep.sh IMACATCH SCENARIO.yaml. Exit 77 (skipped) unless run as root.
set -euo pipefail

imacatch=$1
scenario=$2
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

if [ "$(id -u)" -ne 0 ]; then
  echo "skipped: slurmd must run as root to start jobs"
  exit 77
fi
for tool in mungekey munged slurmctld slurmd sbatch squeue scontrol scancel sinfo; do
  command -v "$tool" >/dev/null || { echo "FAIL: $tool not found (scripts/setup.sh installs slurm-wlm and munge)"; exit 1; }
done

work=$(mktemp -d /tmp/imacatch-slurm.XXXXXX)
source "$here/slurm_cluster.sh"
trap 'slurm_cluster_stop; rm -rf "$work"' EXIT
trap 'exit 130' INT TERM

fail() {
  echo "FAIL: $*"
  exit 1
}

# The job id under key $2 of jobs.json $1 ("" when null).
job_id() { grep -o "\"$2\": \"[0-9]*\"" "$1" | grep -o '[0-9][0-9]*' || true; }

# Waits until none of the jobs of jobs.json $1 is pending or running (60 s at most).
wait_for_jobs() {
  local ids
  ids=$(grep -o '"[0-9][0-9]*"' "$1" | tr -d '"' | paste -sd, -)
  slurm_cluster_wait_for "[ -z \"\$(squeue -h -j $ids -o %i 2>/dev/null)\" ]" 60 ||
    fail "jobs $ids still queued after 60 s: $(squeue 2>&1)"
}

# "STATE EXIT" of a finished job, e.g. "COMPLETED 0:0" (slurmctld keeps it for MinJobAge).
job_end() {
  local info
  info=$(scontrol show job "$1")
  echo "$(grep -o 'JobState=[A-Z_]*' <<<"$info" | cut -d= -f2) $(grep -o ' ExitCode=[0-9:]*' <<<"$info" | cut -d= -f2)"
}

same_outputs() {
  local f
  for f in summary.json trials.csv sweep.json; do
    cmp "$work/local/$f" "$1/$f" || fail "$1/$f differs from the local sweep's"
  done
}

slurm_cluster_start "$work/cluster" || fail "the single-node Slurm did not start"

args=("$scenario" --set perception.mode=direct --set duration_s=0.6 --trials 20 --seed 11)
"$imacatch" sweep "${args[@]}" --jobs 2 --out "$work/local" >/dev/null || fail "local sweep"

# 1. The whole sweep through Slurm.
"$imacatch" sweep "${args[@]}" --out "$work/a" --slurm --shards 4 --array-parallel 2 || fail "submission"
grep -q '^#SBATCH --array=0-3%2$' "$work/a/slurm/shards.sbatch" || fail "shards.sbatch: $(cat "$work/a/slurm/shards.sbatch")"
wait_for_jobs "$work/a/slurm/jobs.json"
[ "$(job_end "$(job_id "$work/a/slurm/jobs.json" merge)")" = "COMPLETED 0:0" ] ||
  fail "merge job: $(job_end "$(job_id "$work/a/slurm/jobs.json" merge)"); $(cat "$work/a/slurm/logs/merge.log")"
[ "$(job_end "$(job_id "$work/a/slurm/jobs.json" merge_after_failure)" | cut -d' ' -f1)" = CANCELLED ] ||
  fail "the failure merge ran although every shard succeeded"
same_outputs "$work/a"
echo "ok: 4 shards on Slurm = the local sweep"

# 2. Resume: only the incomplete shard is submitted again.
rm -r "$work/a/shards/1" "$work/a/summary.json"
timing0=$(cat "$work/a/shards/0/timing.json")
"$imacatch" sweep "${args[@]}" --out "$work/a" --slurm --shards 4 --array-parallel 2 | grep -q '3 of 4 shards complete' ||
  fail "resubmission did not find 3 complete shards"
grep -q '^#SBATCH --array=1%2$' "$work/a/slurm/shards.sbatch" || fail "resubmitted: $(grep array "$work/a/slurm/shards.sbatch")"
wait_for_jobs "$work/a/slurm/jobs.json"
[ "$(cat "$work/a/shards/0/timing.json")" = "$timing0" ] || fail "shard 0 ran again"
same_outputs "$work/a"
echo "ok: resumed shard 1 only"

# 3. A shard cancelled: the jobs are submitted held (SBATCH_HOLD) so that shard 2 is cancelled
# before it can run, then released.
SBATCH_HOLD=1 "$imacatch" sweep "${args[@]}" --out "$work/f" --slurm --shards 4 >/dev/null || fail "submission (held)"
array=$(job_id "$work/f/slurm/jobs.json" shards)
again=$("$imacatch" sweep "${args[@]}" --out "$work/f" --slurm --shards 4 2>&1) && fail "resubmitted while queued: $again"
grep -q "are still queued or running" <<<"$again" || fail "resubmission while queued: $again"
scancel "${array}_2"
scontrol release "$array" "$(job_id "$work/f/slurm/jobs.json" merge)" "$(job_id "$work/f/slurm/jobs.json" merge_after_failure)"
wait_for_jobs "$work/f/slurm/jobs.json"
[ "$(job_end "$(job_id "$work/f/slurm/jobs.json" merge)" | cut -d' ' -f1)" = CANCELLED ] || fail "the afterok merge ran"
[ "$(job_end "$(job_id "$work/f/slurm/jobs.json" merge_after_failure)")" = "FAILED 3:0" ] ||
  fail "failure merge: $(job_end "$(job_id "$work/f/slurm/jobs.json" merge_after_failure)")"
log="$work/f/slurm/logs/merge.log"
grep -q '1 of 4 shards failed or are incomplete' "$log" || fail "merge.log: $(cat "$log")"
grep -q "shard 2: " "$log" || fail "merge.log does not name shard 2: $(cat "$log")"
grep -q "log: $work/f/slurm/logs/shard-2.log" "$log" || fail "merge.log does not name shard 2's log: $(cat "$log")"
[ ! -e "$work/f/summary.json" ] || fail "a summary.json was written although shard 2 failed"
echo "ok: cancelled shard 2 reported by the merge (exit 3)"
