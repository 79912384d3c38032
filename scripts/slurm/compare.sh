#!/usr/bin/env bash
# `relief compare` on a Slurm cluster: the units (mode x camera) of the comparison run as one
# job array of N tasks (`relief compare --shard I/N`), then the same code measures them and
# writes the report (`--merge-only`). SCENE and OUT must be on a filesystem the nodes share.
#   scripts/slurm/compare.sh [--tasks N] [--relief PATH] SCENE OUT [relief compare options...]
# Every compare option (modes, elevations, size, spp, seed, ...) goes to the shards and to the
# merge alike. A rerun resumes: finished units are kept. Exit: 0, 1 (a --fail-above
# threshold), 2 (bad input), 3 (the submission or a task failed: sbatch's code and the tasks'
# logs are named; nothing is merged).
set -euo pipefail

tasks=4
relief="$(cd "$(dirname "$0")/../.." && pwd)/build/tools/relief"
while [ $# -gt 0 ]; do
  case "$1" in
    --tasks) tasks=$2; shift 2 ;;
    --relief) relief=$2; shift 2 ;;
    *) break ;;
  esac
done
if [ $# -lt 2 ]; then
  echo "usage: $0 [--tasks N] [--relief PATH] SCENE OUT [relief compare options...]" >&2
  exit 2
fi
scene=$1 out=$2
shift 2
if ! [[ "$tasks" =~ ^[1-9][0-9]*$ ]]; then
  echo "$0: --tasks $tasks: expected a positive number" >&2
  exit 2
fi
if ! command -v sbatch >/dev/null 2>&1; then
  echo "$0: sbatch not found (install slurm-client, or run relief compare directly)" >&2
  exit 2
fi
mkdir -p "$out"
scene=$(realpath "$scene")
out=$(realpath "$out")
relief=$(realpath "$relief")

# One task per shard; each argument is shell-quoted so that it survives the --wrap line, and
# the task id is expanded by the task's shell.
wrap="$(printf '%q ' "$relief" compare "$scene" -o "$out")--shard \"\$SLURM_ARRAY_TASK_ID/$tasks\""
if [ $# -gt 0 ]; then wrap="$wrap $(printf '%q ' "$@")"; fi
echo "slurm: submitting $tasks tasks" >&2
rc=0
sbatch --parsable --wait --job-name=relief-compare --array=0-$((tasks - 1)) \
  --output="$out/slurm-%A_%a.log" --wrap="$wrap" >/dev/null || rc=$?
if [ "$rc" -ne 0 ]; then
  echo "$0: the job array failed (sbatch exit $rc); the tasks' logs: $out/slurm-*.log;" \
    "a rerun renders only the units that are missing" >&2
  exit 3
fi
echo "slurm: all tasks done; merging" >&2
exec "$relief" compare "$scene" -o "$out" --merge-only "$@"
