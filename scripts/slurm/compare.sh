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

# shellcheck source-path=SCRIPTDIR source=array_options.sh
source "$(dirname "$0")/array_options.sh"
parse_array_options "SCENE OUT [relief compare options...]" 2 "$@"
set -- "${rest[@]}"
scene=$1 out=$2
shift 2
mkdir -p "$out"
scene=$(realpath "$scene")
out=$(realpath "$out")

# One task per shard; each argument is shell-quoted so that it survives sbatch's --wrap line,
# and the task id and its threads are expanded by the task's shell (submit.sh).
quoted_opts=""
if [ $# -gt 0 ]; then quoted_opts=" $(printf '%q ' "$@")"; fi
task="$(printf '%q ' "$relief" compare "$scene" -o "$out")--shard \"\$SLURM_ARRAY_TASK_ID/$tasks\""
task="$task --threads \"\$THREADS\"$quoted_opts"
merge="$(printf '%q ' "$relief" compare "$scene" -o "$out") --merge-only$quoted_opts"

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

exec "$(dirname "$0")/submit.sh" --name relief-compare --out "$out" --tasks "$tasks" \
  --indices "$indices" "${submit_opts[@]}" --task "$task" --merge "$merge"
