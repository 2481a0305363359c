#!/usr/bin/env bash
# A throw-away one-node SLURM cluster on this machine, for tests and for trying a sweep:
#
#   scripts/slurm-local-cluster.sh start DIR [CPUS]   # prints "export SLURM_CONF=DIR/slurm.conf"
#   scripts/slurm-local-cluster.sh stop DIR
#
# start writes DIR/slurm.conf (one node "localhost" with CPUS CPUs, default 4: more than
# the machine has, so that two tasks run at once on 2 cores; select/cons_tres,
# proctrack/linuxproc, MpiDefault=none, no accounting database), and starts munged (its own
# socket DIR/munge.sock, the system key /etc/munge/munge.key, created if missing),
# slurmctld and slurmd, all as root, with state, spool, logs and pid files in DIR. Ports
# are picked free. It waits until the node is idle. stop kills exactly the daemons whose
# pids start recorded in DIR/*.pid (after cancelling the cluster's jobs and waiting for
# their job steps), and nothing else. Needs scripts/setup-slurm.sh first.
set -euo pipefail

cmd=${1:-}
dir=${2:-}
cpus=${3:-4}
[ -n "$cmd" ] && [ -n "$dir" ] || { sed -n '2,13p' "$0"; exit 2; }

pid_alive() { [ -n "$1" ] && kill -0 "$1" 2>/dev/null; }

stop_one() { # name: SIGTERM the recorded pid, wait up to 10 s, then SIGKILL
  local file="$dir/$1.pid" pid
  [ -f "$file" ] || return 0
  pid=$(cat "$file")
  if pid_alive "$pid"; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 100); do pid_alive "$pid" || break; sleep 0.1; done
    pid_alive "$pid" && kill -9 "$pid" 2>/dev/null || true
  fi
  rm -f "$file"
}

free_port() { # a port nothing listens on (bash's /dev/tcp: no python needed)
  local port
  while :; do
    port=$(( 20000 + RANDOM % 40000 ))
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then echo "$port"; return; fi
  done
}

wait_for_file() { # file seconds what
  for _ in $(seq $(( $2 * 10 ))); do [ -s "$1" ] && return 0; sleep 0.1; done
  echo "slurm-local-cluster: $3 did not start (no $1); see $dir/*.log" >&2
  return 1
}

case "$cmd" in
start)
  mkdir -p "$dir"
  dir=$(cd "$dir" && pwd)
  chmod 700 "$dir"
  mkdir -p "$dir/state" "$dir/spool"
  key=/etc/munge/munge.key
  if [ ! -s "$key" ]; then
    mkdir -p /etc/munge
    if command -v mungekey >/dev/null 2>&1; then mungekey --create --keyfile="$key"
    else dd if=/dev/urandom of="$key" bs=1 count=1024 status=none; fi
    chown munge:munge "$key" 2>/dev/null || true
    chmod 400 "$key"
  fi
  ctld_port=$(free_port)
  slurmd_port=$(free_port)
  while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
  cat > "$dir/slurm.conf" <<CONF
# written by scripts/slurm-local-cluster.sh: one node, everything in $dir
ClusterName=shearperc-local
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
# cred_expire: a requeued job waits this long before it may start again (default 120 s)
AuthInfo=socket=$dir/munge.sock,cred_expire=10
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=2,bf_interval=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
# the node has fewer real CPUs than configured: believe the configuration
SlurmdParameters=config_overrides
MinJobAge=600
KillWait=5
InactiveLimit=0
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
  munged --force --socket="$dir/munge.sock" --key-file="$key" --pid-file="$dir/munged.pid" \
    --log-file="$dir/munged.log" --seed-file="$dir/munged.seed"
  wait_for_file "$dir/munged.pid" 10 munged
  export SLURM_CONF="$dir/slurm.conf"
  slurmctld -f "$SLURM_CONF"
  wait_for_file "$dir/slurmctld.pid" 20 slurmctld
  slurmd -f "$SLURM_CONF" -N localhost
  wait_for_file "$dir/slurmd.pid" 20 slurmd
  for _ in $(seq 300); do
    state=$(sinfo -h -N -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.1
  done
  if [ "${state:-}" != idle ]; then
    echo "slurm-local-cluster: node is '${state:-unknown}', not idle after 30 s; see $dir/*.log" >&2
    exit 1
  fi
  echo "export SLURM_CONF=$SLURM_CONF"
  ;;
stop)
  [ -d "$dir" ] || exit 0
  dir=$(cd "$dir" && pwd)
  # cancel this cluster's jobs and let their steps end first: slurmstepd (one per job
  # step, with the job's processes under it) is not a child of slurmd and outlives it
  if [ -f "$dir/slurmctld.pid" ] && pid_alive "$(cat "$dir/slurmctld.pid")"; then
    export SLURM_CONF="$dir/slurm.conf"
    jobs=$(squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ')
    if [ -n "${jobs// /}" ]; then
      # shellcheck disable=SC2086
      scancel $jobs 2>/dev/null || true
      for _ in $(seq 300); do
        [ -z "$(squeue -h -o %A 2>/dev/null)" ] && break
        sleep 0.1
      done
    fi
  fi
  # any slurmstepd still holding a file in this cluster's spool directory is ours
  for proc in /proc/[0-9]*; do
    [ "$(cat "$proc/comm" 2>/dev/null)" = slurmstepd ] || continue
    if ls -l "$proc/fd" 2>/dev/null | grep -q -- "$dir/"; then
      kill -9 "${proc#/proc/}" 2>/dev/null || true
    fi
  done
  stop_one slurmd
  stop_one slurmctld
  stop_one munged
  ;;
*)
  echo "slurm-local-cluster: unknown command '$cmd' (start or stop)" >&2; exit 2 ;;
esac
