#!/usr/bin/env bash
# A bake by a Slurm job array: task I traces band I of N bands of texel rows (`relief bake
# --tile I/N`), and a merge job that depends on the array dilates and writes the maps
# (`--merge-tiles N`), byte for byte what one process bakes. HIGH, LOW and OUT must be on a
# filesystem the nodes share.
#   scripts/slurm/bake.sh [options] HIGH LOW OUT [relief bake options...]
# Options: --tasks N (bands, default 4), --resubmit-failed (submit only the bands whose part is
# missing, then the merge), --relief PATH, and submit.sh's: --cpus-per-task C (each band
# traces with C threads), --time, --partition, --account, --throttle K, --no-wait.
# Exit: 0; 2 (bad input); 3 (the submission or a task failed: the merge did not run).
set -euo pipefail

# shellcheck source-path=SCRIPTDIR source=array_options.sh
source "$(dirname "$0")/array_options.sh"
parse_array_options "HIGH LOW OUT [relief bake options...]" 3 "$@"
set -- "${rest[@]}"
high=$(realpath "$1") low=$(realpath "$2") out=$(realpath -m "$3")
shift 3
mkdir -p "$out"

quoted_opts=""
if [ $# -gt 0 ]; then quoted_opts=" $(printf '%q ' "$@")"; fi
base="$(printf '%q ' "$relief" bake "$high" "$low" -o "$out")"
task="$base--tile \"\$SLURM_ARRAY_TASK_ID/$tasks\" --threads \"\$THREADS\" -q$quoted_opts"
merge="$base--merge-tiles $tasks --threads \"\$THREADS\"$quoted_opts"

indices="0-$((tasks - 1))"
if [ "$resubmit" -eq 1 ]; then
  missing=()
  for ((i = 0; i < tasks; i++)); do
    [ -f "$out/bake-part-$i-of-$tasks.exr" ] || missing+=("$i")
  done
  indices=$(IFS=,; echo "${missing[*]:-}")
  echo "slurm: resubmitting bands ${indices:-(none)} of $tasks" >&2
fi
exec "$(dirname "$0")/submit.sh" --name relief-bake --out "$out" --tasks "$tasks" \
  --indices "$indices" "${submit_opts[@]}" --task "$task" --merge "$merge"
