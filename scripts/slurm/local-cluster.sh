#!/usr/bin/env bash
# A throw-away Slurm cluster on this machine, every file under RUN (nothing in /etc, no
# systemd), for trying and testing job arrays. As root. Emulated nodes n1..nN share the host.
#   scripts/slurm/local-cluster.sh start RUN [NODES] [CPUS]   start munged, slurmctld, NODES
#                                                            slurmd of CPUS CPUs each (2, 1)
#   scripts/slurm/local-cluster.sh stop RUN            stop them (by their pid files)
# After start, `export SLURM_CONF=RUN/slurm.conf` points sbatch/squeue/sinfo at it. The ports
# are free ones the kernel hands out (two clusters can run side by side), and a start that
# fails stops whatever it had started.
set -euo pipefail

cmd=${1:-}
run=${2:-}
if [ -z "$cmd" ] || [ -z "$run" ]; then
  echo "usage: $0 start RUN [NODES] [CPUS] | stop RUN" >&2
  exit 2
fi
run=$(mkdir -p "$run" && cd "$run" && pwd)

stop_pid() {
  local f=$1
  [ -f "$f" ] || return 0
  local pid
  pid=$(cat "$f" 2>/dev/null || true)
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  fi
  rm -f "$f"
}

if [ "$cmd" = stop ]; then
  for f in "$run"/slurmd-*.pid; do stop_pid "$f"; done
  stop_pid "$run/slurmctld.pid"
  stop_pid "$run/munge/munged.pid"
  exit 0
fi
if [ "$cmd" != start ]; then
  echo "$0: unknown command $cmd (start or stop)" >&2
  exit 2
fi

nodes=${3:-2}
cpus=${4:-1}
for n in "$nodes" "$cpus"; do
  [[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "$0: NODES and CPUS must be positive numbers" >&2; exit 2; }
done
for tool in mungekey munged slurmctld slurmd sbatch sinfo python3; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "$0: $tool not found; install slurmctld slurmd slurm-client munge" >&2
    exit 3
  fi
done

# A failed start leaves nothing running.
started=0
on_exit() {
  [ "$started" -eq 1 ] && return
  echo "$0: start failed; stopping what it started (logs: $run/log, $run/munge)" >&2
  for f in "$run"/slurmd-*.pid; do stop_pid "$f"; done
  stop_pid "$run/slurmctld.pid"
  stop_pid "$run/munge/munged.pid"
}
trap on_exit EXIT

# Ports nothing listens on now: bound to port 0, the kernel picks them; closed again, they stay
# free for the daemons unless another program takes them in between (then the start fails and
# cleans up).
mapfile -t ports < <(python3 - "$((nodes + 1))" <<'PY'
import socket, sys
socks = []
for _ in range(int(sys.argv[1])):
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    socks.append(s)
for s in socks:
    print(s.getsockname()[1])
PY
)

mkdir -p "$run/munge" "$run/state" "$run/log"
chmod 0755 "$run" "$run/munge"
[ -f "$run/munge/munge.key" ] || mungekey --create --keyfile="$run/munge/munge.key"
chmod 0600 "$run/munge/munge.key"
munged --key-file="$run/munge/munge.key" --socket="$run/munge/munge.socket" \
  --pid-file="$run/munge/munged.pid" --log-file="$run/munge/munged.log" \
  --seed-file="$run/munge/munged.seed"

{
  echo "ClusterName=relief"
  echo "SlurmctldHost=localhost"
  echo "SlurmUser=root"
  echo "SlurmdUser=root"
  echo "AuthType=auth/munge"
  echo "CredType=cred/munge"
  echo "AuthInfo=socket=$run/munge/munge.socket"
  echo "StateSaveLocation=$run/state"
  echo "SlurmdSpoolDir=$run/state/slurmd-%n"
  echo "SlurmctldPidFile=$run/slurmctld.pid"
  echo "SlurmdPidFile=$run/slurmd-%n.pid"
  echo "SlurmctldLogFile=$run/log/slurmctld.log"
  echo "SlurmdLogFile=$run/log/slurmd-%n.log"
  echo "SlurmctldPort=${ports[0]}"
  echo "ProctrackType=proctrack/linuxproc"
  echo "TaskPlugin=task/none"
  echo "JobAcctGatherType=jobacct_gather/none"
  echo "AccountingStorageType=accounting_storage/none"
  echo "JobCompType=jobcomp/none"
  echo "MpiDefault=none"
  echo "SchedulerType=sched/backfill"
  echo "SchedulerParameters=batch_sched_delay=0,sched_min_interval=0"
  echo "MailProg=/bin/true"
  echo "SelectType=select/cons_tres"
  echo "SelectTypeParameters=CR_Core"
  echo "ReturnToService=2"
  for i in $(seq "$nodes"); do
    echo "NodeName=n$i NodeHostname=localhost NodeAddr=127.0.0.1 Port=${ports[$i]} CPUs=$cpus RealMemory=1024 State=UNKNOWN"
  done
  echo "PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP"
} > "$run/slurm.conf"

export SLURM_CONF="$run/slurm.conf"
slurmctld -f "$SLURM_CONF"
for i in $(seq "$nodes"); do slurmd -f "$SLURM_CONF" -N "n$i"; done
for _ in $(seq 100); do
  idle=$(sinfo -h -N -t idle -o %N 2>/dev/null | sort -u | wc -l || true)
  if [ "$idle" -ge "$nodes" ]; then
    echo "slurm: $nodes nodes of $cpus CPUs idle (port ${ports[0]}); export SLURM_CONF=$SLURM_CONF"
    started=1
    exit 0
  fi
  sleep 0.2
done
echo "$0: the nodes did not come up; see $run/log" >&2
exit 1
