#!/usr/bin/env bash
# A throw-away Slurm cluster on this machine, every file under RUN (nothing in /etc, no
# systemd), for trying and testing job arrays. As root. Emulated nodes n1..nN share the host.
#   scripts/slurm/local-cluster.sh start RUN [NODES]   start munged, slurmctld, N slurmd
#   scripts/slurm/local-cluster.sh stop RUN            stop them (by their pid files)
# After start, `export SLURM_CONF=RUN/slurm.conf` points sbatch/squeue/sinfo at it.
set -euo pipefail

cmd=${1:-}
run=${2:-}
if [ -z "$cmd" ] || [ -z "$run" ]; then
  echo "usage: $0 start RUN [NODES] | stop RUN" >&2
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
for tool in mungekey munged slurmctld slurmd sbatch sinfo; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "$0: $tool not found; install slurmctld slurmd slurm-client munge" >&2
    exit 3
  fi
done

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
  echo "SlurmctldPort=$((6817 + 100))"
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
    echo "NodeName=n$i NodeHostname=localhost NodeAddr=127.0.0.1 Port=$((6917 + i)) CPUs=1 RealMemory=1024 State=UNKNOWN"
  done
  echo "PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP"
} > "$run/slurm.conf"

export SLURM_CONF="$run/slurm.conf"
slurmctld -f "$SLURM_CONF"
for i in $(seq "$nodes"); do slurmd -f "$SLURM_CONF" -N "n$i"; done
for _ in $(seq 100); do
  idle=$(sinfo -h -N -t idle -o %N 2>/dev/null | sort -u | wc -l || true)
  if [ "$idle" -ge "$nodes" ]; then
    echo "slurm: $nodes nodes idle; export SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  sleep 0.2
done
echo "$0: the nodes did not come up; see $run/log" >&2
exit 1
