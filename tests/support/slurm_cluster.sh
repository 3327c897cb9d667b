#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for the Slurm executor's test (and for trying
# docs/cluster.md out): munge, slurmctld and slurmd from Debian's packages (slurm-wlm, munge;
# deploy/install-deps.sh installs them), with a slurm.conf written for localhost.
#
#   slurm_cluster.sh start DIR   writes DIR/slurm.conf, starts the daemons, waits for the node to be idle;
#                                prints SLURM_CONF=DIR/slurm.conf on success
#   slurm_cluster.sh stop DIR    stops the daemons it started (by their pid files) and cancels leftover jobs
#
# Exit status of start: 0 up; 77 Slurm cannot start here (not root, packages missing) and the reason
# on stderr; 1 it should have started and did not (see DIR/*.log). Needs root: the daemons run as
# root (SlurmUser=root), which a throw-away test cluster may.
set -uo pipefail
cmd=${1:-}
dir=${2:-}
[ -n "$cmd" ] && [ -n "$dir" ] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
conf="$dir/slurm.conf"
export SLURM_CONF="$conf"

skip() { echo "slurm_cluster: cannot start Slurm here: $*" >&2; exit 77; }

stop() {
  if [ -f "$conf" ] && command -v scancel >/dev/null; then timeout 10 scancel --user="$(id -u)" >/dev/null 2>&1 || true; fi
  for d in slurmd slurmctld; do
    pidf="$dir/$d.pid"
    [ -f "$pidf" ] || continue
    pid=$(cat "$pidf")
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
    rm -f "$pidf"
  done
  # munged only if this script started it and no other Slurm daemon on the machine may use it.
  if [ -f "$dir/munged.started" ] && ! pgrep -x slurmctld >/dev/null && ! pgrep -x slurmd >/dev/null; then
    /usr/sbin/munged --stop >/dev/null 2>&1 || kill "$(cat /run/munge/munged.pid 2>/dev/null)" 2>/dev/null || true
    rm -f "$dir/munged.started"
  fi
}

if [ "$cmd" = stop ]; then stop; exit 0; fi
[ "$cmd" = start ] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }

[ "$(id -u)" -eq 0 ] || skip "not root (the test cluster's daemons run as root)"
for b in /usr/sbin/munged /usr/sbin/slurmctld /usr/sbin/slurmd sbatch squeue scancel munge unmunge; do
  command -v "$b" >/dev/null || skip "$b is missing (apt-get install slurm-wlm munge; deploy/install-deps.sh)"
done

# munge: a key (root, 0400), then munged as root; reuse one that already answers.
if ! (munge -n | unmunge) >/dev/null 2>&1; then
  mkdir -p /etc/munge /run/munge /var/lib/munge /var/log/munge
  if [ ! -s /etc/munge/munge.key ]; then
    head -c 1024 /dev/urandom > /etc/munge/munge.key
  fi
  chown root:root /etc/munge/munge.key /etc/munge /run/munge /var/lib/munge /var/log/munge
  chmod 0400 /etc/munge/munge.key
  chmod 0755 /run/munge
  /usr/sbin/munged --force >"$dir/munged.log" 2>&1 || { cat "$dir/munged.log" >&2; echo "slurm_cluster: munged did not start" >&2; exit 1; }
  touch "$dir/munged.started"
  for _ in $(seq 50); do (munge -n | unmunge) >/dev/null 2>&1 && break; sleep 0.1; done
  (munge -n | unmunge) >/dev/null 2>&1 || { echo "slurm_cluster: munge does not answer" >&2; exit 1; }
fi

host=$(hostname -s)
cpus=$(nproc)
# ADH_SLURM_CPUS caps the node's CPUs below the machine's (a test that needs jobs to wait).
if [ -n "${ADH_SLURM_CPUS:-}" ] && [ "$ADH_SLURM_CPUS" -lt "$cpus" ]; then cpus=$ADH_SLURM_CPUS; fi
mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 9 / 10 ))
pick_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
ctld_port=$(pick_port)
d_port=$(pick_port)
mkdir -p "$dir/state" "$dir/spool"
cat > "$conf" <<CONF
# Written by tests/support/slurm_cluster.sh: one node, this machine.
ClusterName=adhpacktest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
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
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
SchedulerType=sched/backfill
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
KillWait=5
MpiDefault=none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

/usr/sbin/slurmctld -f "$conf" >"$dir/slurmctld.out" 2>&1 || { tail -5 "$dir/slurmctld.log" >&2; echo "slurm_cluster: slurmctld did not start" >&2; exit 1; }
/usr/sbin/slurmd -f "$conf" >"$dir/slurmd.out" 2>&1 || { tail -5 "$dir/slurmd.log" >&2; stop; echo "slurm_cluster: slurmd did not start" >&2; exit 1; }
for _ in $(seq 150); do
  state=$(sinfo --noheader -o %t 2>/dev/null | head -1)
  [ "$state" = idle ] && { echo "SLURM_CONF=$conf"; exit 0; }
  sleep 0.2
done
echo "slurm_cluster: the node did not become idle (state '${state:-?}'); see $dir/slurmctld.log and $dir/slurmd.log" >&2
stop
exit 1
