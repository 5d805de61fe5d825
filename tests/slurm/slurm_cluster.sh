# A throw-away single-node Slurm (Debian's slurm-wlm 22.05 + munge) for the tests, sourced by them:
#   slurm_cluster_start DIR    munged, slurmctld and slurmd on 127.0.0.1 with a generated munge key
#                              and a minimal slurm.conf in DIR; exports SLURM_CONF; waits until the
#                              node is idle. Needs root (slurmd runs jobs as their user).
#   slurm_cluster_stop         cancels every job, waits for them to end, stops the daemons it
#                              started (by PID), and waits until they are gone.
# The caller traps EXIT with slurm_cluster_stop before starting. The daemons run in the foreground
# as children of the calling shell (same process group), so a runner that kills the test's process
# group kills them too, and a watchdog stops them when the calling shell dies without running its
# trap (SIGKILL). Nothing is installed or changed outside DIR.

SLURM_CLUSTER_PIDS=()
SLURM_CLUSTER_DIR=""
SLURM_CLUSTER_WATCHDOG=""

# A TCP port on 127.0.0.1 where nothing listens, from a range picked by the shell's PID (so that
# two test runs at once, or an installed Slurm on its default ports 6817/6818, do not collide).
slurm_cluster_free_port() {
  local port=$((20000 + ($$ * 7 + $1 * 101) % 30000))
  while (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; do port=$((port + 1)); done
  echo "$port"
}

slurm_cluster_write_conf() {
  local dir=$1 ctld_port slurmd_port cpus
  ctld_port=$(slurm_cluster_free_port 1)
  slurmd_port=$(slurm_cluster_free_port 2)
  [ "$slurmd_port" = "$ctld_port" ] && slurmd_port=$((ctld_port + 1))
  cpus=$(nproc)
  cat >"$dir/slurm.conf" <<EOF
ClusterName=imacatch-test
SlurmctldHost=$(hostname -s)(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
SwitchType=switch/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
MinJobAge=600
SchedulerType=sched/builtin
SchedulerParameters=batch_sched_delay=0,sched_interval=1
NodeName=imacatch-node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=imacatch-node Default=YES MaxTime=INFINITE State=UP
EOF
}

# Waits up to $2 seconds for the command $1 to succeed.
slurm_cluster_wait_for() {
  local deadline=$(($(date +%s) + $2))
  until eval "$1" >/dev/null 2>&1; do
    [ "$(date +%s)" -ge "$deadline" ] && return 1
    sleep 0.2
  done
}

slurm_cluster_start() {
  local dir=$1
  SLURM_CLUSTER_DIR=$dir
  mkdir -p "$dir/munge" "$dir/state" "$dir/spool"
  chmod 0700 "$dir" "$dir/munge"
  mungekey --create --keyfile="$dir/munge/munge.key" >/dev/null
  slurm_cluster_write_conf "$dir"
  export SLURM_CONF="$dir/slurm.conf"

  munged --foreground --force --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/munge/munged.log" \
    --seed-file="$dir/munge/munged.seed" 2>>"$dir/munge/munged.stderr" &
  SLURM_CLUSTER_PIDS+=($!)
  slurm_cluster_wait_for "[ -S '$dir/munge/munge.socket' ]" 10 || { echo "munged did not start" >&2; return 1; }

  slurmctld -D -f "$SLURM_CONF" >>"$dir/slurmctld.stdout" 2>&1 &
  SLURM_CLUSTER_PIDS+=($!)
  slurmd -D -N imacatch-node -f "$SLURM_CONF" >>"$dir/slurmd.stdout" 2>&1 &
  SLURM_CLUSTER_PIDS+=($!)

  # Stops the daemons when this shell disappears without running its EXIT trap.
  local parent=$$
  (
    nap=""
    trap '' INT
    trap 'kill $nap 2>/dev/null; exit 0' TERM
    while kill -0 "$parent" 2>/dev/null; do
      sleep 1 &
      nap=$!
      wait $nap
    done
    kill "${SLURM_CLUSTER_PIDS[@]}" 2>/dev/null
  ) </dev/null >/dev/null 2>&1 &
  SLURM_CLUSTER_WATCHDOG=$!

  if ! slurm_cluster_wait_for "[ \"\$(sinfo -h -n imacatch-node -o %t)\" = idle ]" 30; then
    echo "the Slurm node did not become idle; logs in $dir:" >&2
    tail -n 20 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 2>/dev/null
    return 1
  fi
}

# Safe under set -e (every step may fail: a daemon that already died, no job left).
slurm_cluster_stop() {
  if [ ${#SLURM_CLUSTER_PIDS[@]} -eq 0 ]; then return 0; fi
  if [ -n "${SLURM_CONF:-}" ]; then
    scancel --quiet --full --user=root 2>/dev/null || true
    slurm_cluster_wait_for "[ -z \"\$(squeue -h -o %i)\" ]" 20 || true
  fi
  kill "${SLURM_CLUSTER_PIDS[@]}" $SLURM_CLUSTER_WATCHDOG 2>/dev/null || true
  local pid
  for pid in "${SLURM_CLUSTER_PIDS[@]}" $SLURM_CLUSTER_WATCHDOG; do wait "$pid" 2>/dev/null || true; done
  SLURM_CLUSTER_PIDS=()
  SLURM_CLUSTER_WATCHDOG=""
}
