#!/usr/bin/env bash
# How `relief merge` scales with the number of bands: renders SCENE at W x H as N bands for
# each N given (N processes, 2 at a time), merges them, and prints N, the merge's wall time and
# the bands' total size; checks each merge against one render of the whole image.
#   scripts/slurm/merge_timing.sh [SCENE] [WxH] [N...]   (default: scenes/demo.json 512x1024 1 4 16 64 256 1024)
set -euo pipefail
cd "$(dirname "$0")/../.."
scene=${1:-scenes/demo.json}
size=${2:-512x1024}
shift $(($# > 2 ? 2 : $#)) || true
counts=("$@")
[ ${#counts[@]} -gt 0 ] || counts=(1 4 16 64 256 1024)
relief=${RELIEF:-build/tools/relief}
w=${size%x*} h=${size#*x}
dir=$(mktemp -d -t relief-merge-timing.XXXXXX)
trap 'rm -rf "$dir"' EXIT
common=(--width "$w" --height "$h" --spp 1 --threads 1 -q)
"$relief" render "$scene" -o "$dir/whole.exr" --no-png "${common[@]}"
printf '%8s %12s %12s %10s\n' bands merge_s bands_MB identical
for n in "${counts[@]}"; do
  rm -rf "$dir/b" && mkdir -p "$dir/b"
  seq 0 $((n - 1)) | xargs -P 2 -I{} "$relief" render "$scene" -o "$dir/b/{}.exr" \
    --tile "{}/$n" "${common[@]}"
  start=$(date +%s.%N)
  "$relief" merge "$dir"/b/*.exr -o "$dir/merged.exr" >/dev/null
  end=$(date +%s.%N)
  mb=$(du -sm "$dir/b" | cut -f1)
  same=$("$relief" diff "$dir/merged.exr" "$dir/whole.exr" --layers beauty,normal,position,depth \
    --metric max --fail-above 0 >/dev/null 2>&1 && echo yes || echo NO)
  printf '%8d %12.3f %12s %10s\n' "$n" "$(awk -v a="$start" -v b="$end" 'BEGIN {print b - a}')" "$mb" "$same"
done
