#!/usr/bin/env bash
# A one-node Slurm cluster on loopback, for tests and for trying the job
# arrays of tools/slurm/ on one machine (docs/cluster.md):
#   tools/slurm/cluster.sh start STATE_DIR [CPUS]   prints the SLURM_CONF to export
#   tools/slurm/cluster.sh stop STATE_DIR
# Everything it makes lives in STATE_DIR: a fresh munge key and socket, a
# slurm.conf on free loopback ports, the daemons' logs, pids and spool. It
# runs munged, slurmctld and slurmd as the calling user (Debian's slurm-wlm
# and munge; no cgroups, no accounting). Nothing outside STATE_DIR changes.
set -euo pipefail

usage() { echo "usage: $0 start|stop STATE_DIR [CPUS]" >&2; exit 64; }
[ $# -ge 2 ] || usage
action=$1
state=$(realpath -m "$2")
cpus=${3:-$(nproc)}

free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'
}

stop() {
  # Jobs first, so that no task outlives the cluster (and its folder).
  if [ -f "$state/slurm.conf" ] && [ -f "$state/slurmctld.pid" ]; then
    SLURM_CONF="$state/slurm.conf" scancel --full --user "$(id -un)" 2>/dev/null || true
    for _ in $(seq 50); do
      [ -z "$(SLURM_CONF="$state/slurm.conf" squeue -h -o %i 2>/dev/null || true)" ] && break
      sleep 0.1
    done
  fi
  for d in slurmd slurmctld munged; do
    if [ -f "$state/$d.pid" ]; then
      kill "$(cat "$state/$d.pid")" 2>/dev/null || true
    fi
  done
  for d in slurmd slurmctld munged; do
    if [ -f "$state/$d.pid" ]; then
      pid=$(cat "$state/$d.pid")
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
      rm -f "$state/$d.pid"
    fi
  done
  rm -f "$state/slurm.conf"
}

wait_for() {  # what, seconds, command...
  local what=$1 seconds=$2; shift 2
  for _ in $(seq $((seconds * 10))); do
    if "$@" >/dev/null 2>&1; then return 0; fi
    sleep 0.1
  done
  echo "cluster.sh: $what did not come up in ${seconds} s; its log:" >&2
  tail -n 30 "$state/$what.log" >&2 2>/dev/null || true
  stop
  exit 1
}

case "$action" in
  stop) stop; exit 0 ;;
  start) ;;
  *) usage ;;
esac

for t in munged mungekey slurmctld slurmd sinfo scontrol squeue scancel python3; do
  command -v "$t" >/dev/null || { echo "cluster.sh: $t is missing (tools/setup.sh installs slurm-wlm and munge)" >&2; exit 69; }
done
if [ -e "$state/slurm.conf" ]; then
  echo "cluster.sh: $state already holds a cluster; stop it or pick another folder" >&2
  exit 73
fi
mkdir -p "$state"/{munge,spool/ctld,spool/d,run}
chmod 700 "$state/munge"
mungekey --create --keyfile="$state/munge/munge.key" --force >/dev/null 2>&1 ||
  { echo "cluster.sh: mungekey failed" >&2; exit 1; }
chmod 600 "$state/munge/munge.key"
munged --key-file="$state/munge/munge.key" --socket="$state/munge/munge.socket" \
  --pid-file="$state/munged.pid" --log-file="$state/munged.log" --seed-file="$state/munge/seed" \
  --force >/dev/null 2>&1 || { cat "$state/munged.log" >&2; exit 1; }

user=$(id -un)
host=$(hostname -s)
ctld_port=$(free_port)
d_port=$(free_port)
while [ "$d_port" = "$ctld_port" ]; do d_port=$(free_port); done
cat >"$state/slurm.conf" <<CONF
# Written by tools/slurm/cluster.sh: one node on loopback.
ClusterName=adhuc
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$state/munge/munge.socket
StateSaveLocation=$state/spool/ctld
SlurmdSpoolDir=$state/spool/d
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
ProctrackType=proctrack/pgid
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MaxArraySize=10001
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=adhuc Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$state/slurm.conf"
slurmctld -i -f "$SLURM_CONF" >"$state/slurmctld.out" 2>&1 || { tail "$state/slurmctld.log" >&2; stop; exit 1; }
wait_for slurmctld 30 scontrol ping
slurmd -f "$SLURM_CONF" -N "$host" >"$state/slurmd.out" 2>&1 || { tail "$state/slurmd.log" >&2; stop; exit 1; }
wait_for slurmd 30 bash -c "sinfo -h -N -o %T | grep -qE '^(idle|mixed|allocated)'"
echo "$SLURM_CONF"
