#!/usr/bin/env bash
# A job array and a merge job that depends on it, for the scripts beside this one
# (compare.sh, render.sh, bake.sh): the array runs TASK once per index, the merge runs MERGE
# after every task succeeded (`--dependency=afterok`, cancelled rather than left pending when
# one fails). Both run in Slurm: closing the submitting shell loses nothing.
#   scripts/slurm/submit.sh --name NAME --out DIR --tasks N --task CMD --merge CMD [options]
# CMD is a shell command line; it may use $SLURM_ARRAY_TASK_ID and $THREADS (the task's CPUs).
# Options:
#   --indices LIST       the tasks to submit ("0-3", "1,4"; default: all N; "" submits the
#                        merge alone)
#   --cpus-per-task C    sbatch's; $THREADS in CMD is SLURM_CPUS_PER_TASK
#   --time T, --partition P, --account A   passed to sbatch for the array and the merge
#   --throttle K         at most K tasks at once (--array=LIST%K)
#   --no-wait            submit and return (the job ids are printed); default: wait for the merge
# Logs: DIR/slurm-ARRAY_TASK.log per task (its first line names the node and its threads, its
# last the exit code), DIR/slurm-merge-JOB.log for the merge.
# Exit: the merge's exit code; 2 (bad options); 3 (the submission or a task failed: the merge
# did not run).
set -euo pipefail

name="" out="" tasks="" indices="-" task="" merge="" cpus=1 wait=1 throttle=""
sbatch_opts=()
while [ $# -gt 0 ]; do
  case "$1" in
    --name) name=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --tasks) tasks=$2; shift 2 ;;
    --indices) indices=$2; shift 2 ;;
    --task) task=$2; shift 2 ;;
    --merge) merge=$2; shift 2 ;;
    --cpus-per-task) cpus=$2; shift 2 ;;
    --time|--partition|--account) sbatch_opts+=("$1=$2"); shift 2 ;;
    --throttle) throttle=$2; shift 2 ;;
    --no-wait) wait=0; shift ;;
    *) echo "$0: unknown option $1" >&2; exit 2 ;;
  esac
done
if [ -z "$name" ] || [ -z "$out" ] || [ -z "$task" ] || [ -z "$merge" ]; then
  echo "usage: $0 --name NAME --out DIR --tasks N --task CMD --merge CMD [--indices LIST]" \
    "[--cpus-per-task C] [--time T] [--partition P] [--account A] [--throttle K] [--no-wait]" >&2
  exit 2
fi
# shellcheck source-path=SCRIPTDIR source=array_options.sh
source "$(dirname "$0")/array_options.sh"
check_array_options "$tasks" "$cpus" "$throttle"
[ "$indices" != "-" ] || indices="0-$((tasks - 1))"
mkdir -p "$out"

# Each job's last line is its exit code, which the waiting script reads back.
task="THREADS=\${SLURM_CPUS_PER_TASK:-1}; echo \"task \$SLURM_ARRAY_TASK_ID/$tasks on \$(hostname) with \$THREADS threads\"; $task; rc=\$?; echo \"relief-exit: \$rc\"; exit \$rc"
merge="THREADS=\${SLURM_CPUS_PER_TASK:-1}; $merge; rc=\$?; echo \"relief-exit: \$rc\"; exit \$rc"

# "0-3" or "1,4" -> 0 1 2 3 or 1 4.
expand_indices() {
  local part
  for part in ${1//,/ }; do
    if [[ "$part" == *-* ]]; then seq "${part%-*}" "${part#*-}"; else echo "$part"; fi
  done
}

rc=0
array=""
if [ -n "$indices" ]; then
  array=$(sbatch --parsable --job-name="$name" "${sbatch_opts[@]}" --cpus-per-task="$cpus" \
    --array="$indices${throttle:+%$throttle}" --output="$out/slurm-%A_%a.log" \
    --wrap="$task") || rc=$?
  if [ "$rc" -ne 0 ]; then
    echo "$0: sbatch refused the job array (exit $rc)" >&2
    exit 3
  fi
  array=${array%%;*}
fi
# The merge waits for every task to succeed; if one fails it is cancelled, not left pending.
dependency=()
if [ -n "$array" ]; then dependency=(--dependency="afterok:$array" --kill-on-invalid-dep=yes); fi
merge_job=$(sbatch --parsable --job-name="$name-merge" "${sbatch_opts[@]}" \
  --cpus-per-task="$cpus" "${dependency[@]}" \
  --output="$out/slurm-merge-%j.log" --wrap="$merge") || rc=$?
if [ "$rc" -ne 0 ]; then
  echo "$0: sbatch refused the merge job (exit $rc); the array $array runs without it" >&2
  exit 3
fi
merge_job=${merge_job%%;*}
echo "slurm: job array ${array:-(none)} (tasks ${indices:-none} of $tasks, $cpus CPUs each), merge job $merge_job" >&2
echo "slurm: logs in $out/slurm-${array}_*.log and $out/slurm-merge-$merge_job.log" >&2
[ "$wait" -eq 1 ] || exit 0

# Wait for the merge: it ends when it has run, or is cancelled when a task failed.
while squeue -h -j "$merge_job" 2>/dev/null | grep -q .; do sleep 1; done
log="$out/slurm-merge-$merge_job.log"
if [ ! -f "$log" ]; then
  failed=()
  for i in $(expand_indices "$indices"); do
    grep -q "relief-exit: 0" "$out/slurm-${array}_$i.log" 2>/dev/null || failed+=("$i")
  done
  echo "$0: a task of the job array failed (tasks without a result: ${failed[*]:-?}), so the" \
    "merge did not run; see $out/slurm-${array}_*.log; a rerun with --resubmit-failed runs" \
    "only the unfinished tasks" >&2
  exit 3
fi
cat "$log"
status=$(grep -o 'relief-exit: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
exit "${status:-0}"
