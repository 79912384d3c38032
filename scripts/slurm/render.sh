#!/usr/bin/env bash
# One image rendered by a Slurm job array: task I renders band I of N (`relief render --tile
# I/N`) into OUT.parts/, and a merge job that depends on the array joins the bands into OUT
# (`relief merge`), pixel for pixel what one process renders. SCENE and OUT must be on a
# filesystem the nodes share.
#   scripts/slurm/render.sh [options] SCENE OUT.exr [relief render options...]
# Options: --tasks N (bands, default 4), --resubmit-failed (submit only the bands whose part is
# missing, then the merge), --relief PATH, and submit.sh's: --cpus-per-task C (each band
# renders with C threads), --time, --partition, --account, --throttle K, --no-wait.
# Exit: 0; 2 (bad input); 3 (the submission or a task failed: the merge did not run).
set -euo pipefail

# shellcheck source-path=SCRIPTDIR source=array_options.sh
source "$(dirname "$0")/array_options.sh"
parse_array_options "SCENE OUT.exr [relief render options...]" 2 "$@"
set -- "${rest[@]}"
scene=$(realpath "$1") out=$(realpath -m "$2")
shift 2
parts="${out%.exr}.parts"
mkdir -p "$parts"
part() { echo "$parts/band-$1-of-$tasks.exr"; }

quoted_opts=""
if [ $# -gt 0 ]; then quoted_opts=" $(printf '%q ' "$@")"; fi
task="$(printf '%q ' "$relief" render "$scene")-o \"$parts/band-\$SLURM_ARRAY_TASK_ID-of-$tasks.exr\""
task="$task --tile \"\$SLURM_ARRAY_TASK_ID/$tasks\" --threads \"\$THREADS\" -q$quoted_opts"
merge="$(printf '%q ' "$relief" merge) -o $(printf '%q' "$out")"
for ((i = 0; i < tasks; i++)); do merge="$merge $(printf '%q' "$(part "$i")")"; done

indices="0-$((tasks - 1))"
if [ "$resubmit" -eq 1 ]; then
  missing=()
  for ((i = 0; i < tasks; i++)); do [ -f "$(part "$i")" ] || missing+=("$i"); done
  indices=$(IFS=,; echo "${missing[*]:-}")
  echo "slurm: resubmitting bands ${indices:-(none)} of $tasks" >&2
fi
exec "$(dirname "$0")/submit.sh" --name relief-render --out "$parts" --tasks "$tasks" \
  --indices "$indices" "${submit_opts[@]}" --task "$task" --merge "$merge"
