#!/usr/bin/env bash
# `relief compare` on a Slurm cluster: the units (mode x camera) of the comparison run as one
# job array of N tasks (`relief compare --shard I/N`), and a merge job that depends on it
# (`--dependency=afterok`) measures them and writes the report (`--merge-only`). Both run in
# Slurm: closing the submitting shell loses nothing. SCENE and OUT must be on a filesystem the
# nodes share.
#   scripts/slurm/compare.sh [options] SCENE OUT [relief compare options...]
# Options:
#   --tasks N            the array's tasks (default 4)
#   --cpus-per-task C    sbatch's; each task renders with C threads (SLURM_CPUS_PER_TASK)
#   --time T, --partition P, --account A   passed to sbatch for the array and the merge
#   --throttle K         at most K tasks at once (--array=0-(N-1)%K)
#   --no-wait            submit and return (the job ids are printed); default: wait for the merge
#   --resubmit-failed    submit only the tasks whose units are not all complete (a cancelled or
#                        failed task, a node lost), with the same --tasks, then the merge
#   --relief PATH        the relief binary the nodes run (default: this tree's build)
# Every compare option (modes, elevations, size, spp, seed, ...) goes to the shards and to the
# merge alike. A rerun resumes: finished units are kept and tasks skip them.
# Logs: OUT/slurm-ARRAY_TASK.log per task, OUT/slurm-merge-JOB.log for the merge.
# Exit: 0; 1 (a --fail-above threshold, from the merge); 2 (bad input); 3 (the submission or
# a task failed: the merge did not run; a rerun renders only the units that are missing).
set -euo pipefail

tasks=4 cpus=1 wait=1 throttle="" resubmit=0
sbatch_opts=()
relief="$(cd "$(dirname "$0")/../.." && pwd)/build/tools/relief"
while [ $# -gt 0 ]; do
  case "$1" in
    --tasks) tasks=$2; shift 2 ;;
    --cpus-per-task) cpus=$2; shift 2 ;;
    --time|--partition|--account) sbatch_opts+=("$1=$2"); shift 2 ;;
    --throttle) throttle=$2; shift 2 ;;
    --no-wait) wait=0; shift ;;
    --resubmit-failed) resubmit=1; shift ;;
    --relief) relief=$2; shift 2 ;;
    *) break ;;
  esac
done
if [ $# -lt 2 ]; then
  echo "usage: $0 [--tasks N] [--cpus-per-task C] [--time T] [--partition P] [--account A]" \
    "[--throttle K] [--no-wait] [--resubmit-failed] [--relief PATH] SCENE OUT" \
    "[relief compare options...]" >&2
  exit 2
fi
scene=$1 out=$2
shift 2
for pair in "tasks:$tasks" "cpus-per-task:$cpus" ${throttle:+"throttle:$throttle"}; do
  if ! [[ "${pair#*:}" =~ ^[1-9][0-9]*$ ]]; then
    echo "$0: --${pair%%:*} ${pair#*:}: expected a positive number" >&2
    exit 2
  fi
done
if ! command -v sbatch >/dev/null 2>&1; then
  echo "$0: sbatch not found (install slurm-client, or run relief compare directly)" >&2
  exit 2
fi
mkdir -p "$out"
scene=$(realpath "$scene")
out=$(realpath "$out")
relief=$(realpath "$relief")

# One task per shard; each argument is shell-quoted so that it survives the --wrap line, and
# the task id and its CPUs are expanded by the task's shell.
quoted_opts=""
if [ $# -gt 0 ]; then quoted_opts=" $(printf '%q ' "$@")"; fi
task="$(printf '%q ' "$relief" compare "$scene" -o "$out")--shard \"\$SLURM_ARRAY_TASK_ID/$tasks\""
task="$task --threads \"\${SLURM_CPUS_PER_TASK:-1}\"$quoted_opts"
task="echo \"task \$SLURM_ARRAY_TASK_ID/$tasks on \$(hostname) with \${SLURM_CPUS_PER_TASK:-1} threads\"; $task"
merge="$(printf '%q ' "$relief" compare "$scene" -o "$out") --merge-only$quoted_opts"
# Each job's last line is its exit code, which the waiting script reads back.
task="$task; rc=\$?; echo \"relief-exit: \$rc\"; exit \$rc"
merge="$merge; rc=\$?; echo \"relief-exit: \$rc\"; exit \$rc"

# "0-3" or "1,4" -> 0 1 2 3 or 1 4.
expand_indices() {
  local part
  for part in ${1//,/ }; do
    if [[ "$part" == *-* ]]; then seq "${part%-*}" "${part#*-}"; else echo "$part"; fi
  done
}

# The tasks to run: all, or (--resubmit-failed) those whose units are not all complete, as
# relief itself finds them (the units' keys, as a resumed run checks them).
indices="0-$((tasks - 1))"
if [ "$resubmit" -eq 1 ]; then
  indices=$("$relief" compare "$scene" -o "$out" --missing-shards "$tasks" -q "$@") || {
    echo "$0: relief compare --missing-shards failed" >&2
    exit 2
  }
  if [ -z "$indices" ]; then
    echo "slurm: every task of $tasks is complete; submitting the merge alone" >&2
  else
    echo "slurm: resubmitting tasks $indices of $tasks" >&2
  fi
fi

rc=0
array=""
if [ -n "$indices" ]; then
array=$(sbatch --parsable --job-name=relief-compare "${sbatch_opts[@]}" --cpus-per-task="$cpus" \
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
merge_job=$(sbatch --parsable --job-name=relief-compare-merge "${sbatch_opts[@]}" \
  --cpus-per-task="$cpus" "${dependency[@]}" \
  --output="$out/slurm-merge-%j.log" --wrap="$merge") || rc=$?
if [ "$rc" -ne 0 ]; then
  echo "$0: sbatch refused the merge job (exit $rc); the array $array runs without it" >&2
  exit 3
fi
merge_job=${merge_job%%;*}
echo "slurm: job array ${array:-(none)} (tasks $indices of $tasks, $cpus CPUs each), merge job $merge_job" >&2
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
    "merge did not run; see $out/slurm-${array}_*.log; a rerun renders only the missing units" >&2
  exit 3
fi
cat "$log"
status=$(grep -o 'relief-exit: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
exit "${status:-0}"
