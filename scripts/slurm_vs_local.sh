#!/usr/bin/env bash
# Runs one sweep twice, locally (--jobs = all cores) and through a throw-away single-node Slurm
# (tests/slurm/slurm_cluster.sh, one CPU per shard, all cores busy), then compares summary.json
# and trials.csv and prints both wall times. Needs root (slurmd). Example (issue 20's figure):
#   bash scripts/slurm_vs_local.sh build/bin/imacatch /tmp/cmp 8 configs/throw-2d.yaml --trials 200 --seed 1
set -euo pipefail
imacatch=$(realpath "$1")
out=$2
shards=$3
shift 3
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$root/tests/slurm/slurm_cluster.sh"
rm -rf "$out"
mkdir -p "$out"
trap slurm_cluster_stop EXIT
slurm_cluster_start "$out/cluster"

t0=$(date +%s%N)
"$imacatch" sweep "$@" --out "$out/local" >/dev/null
t1=$(date +%s%N)
"$imacatch" sweep "$@" --out "$out/slurm" --slurm --shards "$shards" --array-parallel "$(nproc)"
ids=$(grep -o '"[0-9][0-9]*"' "$out/slurm/slurm/jobs.json" | tr -d '"' | paste -sd, -)
while [ -n "$(squeue -h -j "$ids" -o %i 2>/dev/null)" ]; do sleep 1; done
t2=$(date +%s%N)

seconds() { echo "$((($2 - $1) / 1000000000)).$(printf %03d $(((($2 - $1) / 1000000) % 1000)))"; }
echo "local sweep: $(seconds "$t0" "$t1") s; Slurm ($shards shards, submission to merge end): $(seconds "$t1" "$t2") s"
for f in summary.json trials.csv; do
  if cmp "$out/local/$f" "$out/slurm/$f"; then echo "$f: identical"; else echo "$f: DIFFERENT"; fi
done
