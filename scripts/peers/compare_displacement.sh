#!/usr/bin/env bash
# True displacement, Relief against Blender Cycles, side by side in one run, on
# scenes/bench/bricks_image_plane.json: a 2 m plane displaced by the ambientCG Bricks061 height
# image (needs ../shared/data), diced to 1-pixel micro-edges by both (Relief's adaptive
# tessellation, Cycles' adaptive subdivision), 512 x 512, same camera, lights and material.
#
# Prints, for Relief tessellate, Relief embree_grid and Cycles:
#   - the time to build the displaced surface and to render, and memory: Relief's vertex data
#     plus Embree's (its memory monitor); Cycles' own peak ("Peak" in its status line);
#   - image agreement: relMSE of Relief against Cycles next to the noise floor, the relMSE
#     between two renders of the same renderer with different seeds. Two unbiased estimates of
#     the same image differ by (noise_relief + noise_cycles) / 2 in expectation, so a ratio
#     near 1 means "equal within the noise of both".
# Usage: scripts/peers/compare_displacement.sh [spp] [threads]
set -euo pipefail
cd "$(dirname "$0")/../.."
spp=${1:-64}
threads=${2:-$(nproc)}
scene=scenes/bench/bricks_image_plane.json
if [ ! -d ../shared/data/textures/ambientCG_Bricks061_1K-JPG ]; then
  echo "skipped: $scene needs ../shared/data/textures (the ambientCG Bricks061 set)"
  exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
relief=build/tools/relief

render_relief() {  # method seed out
  python3 - "$scene" "$1" "$tmp/scene-$1.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["materials"]["bricks"]["detail"][0]["method"] = sys.argv[2]
s["materials"]["bricks"]["detail"][0]["height"]["texture"] = \
    __import__("os").path.abspath(__import__("os").path.join("scenes/bench",
        s["materials"]["bricks"]["detail"][0]["height"]["texture"]))
json.dump(s, open(sys.argv[3], "w"))
PY
  "$relief" render "$tmp/scene-$1.json" -o "$3" --spp "$spp" --seed "$2" --threads "$threads" \
    --no-png 2>&1
}
relmse() { "$relief" diff "$1" "$2" --layers beauty 2>&1 | awk '/^relMSE/ {print $2}'; }

printf '| renderer | micro-triangles | build s | render s | memory MiB |\n|---|---|---|---|---|\n'
for method in tessellate embree_grid; do
  out=$(render_relief "$method" 0 "$tmp/relief-$method.exr")
  render_relief "$method" 1 "$tmp/relief-$method-seed1.exr" > /dev/null
  micro=$(echo "$out" | sed -n 's/.*: \([0-9.]*\) M micro-triangles.*/\1 M/p')
  tess=$(echo "$out" | sed -n 's/.* levels [0-9-]*, \([0-9.]*\) s, .*/\1/p')
  bvh=$(echo "$out" | sed -n 's/.*(BVH \([0-9.]*\) s,.*/\1/p')
  render=$(echo "$out" | sed -n 's/^rendered .* in \([0-9.]*\) s .*/\1/p')
  mem=$(echo "$out" | sed -n 's/.*, \([0-9.]*\) MiB of vertex data.* \([0-9.]*\) MiB (Embree).*/\1 \2/p' |
        awk '{printf "%.0f (%.0f vertex data + %.0f Embree)", $1 + $2, $1, $2}')
  build=$(awk -v a="$tess" -v b="$bvh" 'BEGIN {printf "%.2f", a + b}')
  printf '| Relief %s | %s | %s | %s | %s |\n' "$method" "$micro" "$build" "$render" "$mem"
done
for seed in 0 1; do
  log=$(blender -b --factory-startup -P scripts/peers/cycles_displacement.py -- \
        "$tmp/cycles-$seed.exr" "$spp" "$threads" "$seed" 2>&1)
  [ "$seed" = 0 ] && cycles_log=$log
done
peak=$(echo "$cycles_log" | sed -n 's/.*(Peak \([0-9.]*\)M).*/\1/p' | sort -n | tail -1)
seconds=$(echo "$cycles_log" | sed -n 's/.*CYCLES_DISPLACEMENT seconds=\([0-9.]*\).*/\1/p')
sync=$(echo "$cycles_log" | grep -m1 -o 'Time:[0-9:.]* | Mem:[^|]*| [^|]*| Sample 0/' | head -1 |
       sed -n 's/Time:\([0-9:.]*\).*/\1/p')
printf '| Cycles (adaptive subdivision, dicing 1 px) | - | %s (to the first sample) | %s (total) | %s (peak) |\n' \
  "$sync" "$seconds" "$peak"
echo
for method in tessellate embree_grid; do
  echo "Relief $method vs Cycles: relMSE $(relmse "$tmp/relief-$method.exr" "$tmp/cycles-0.exr")"
done
echo "noise floor: Relief seed 0 vs 1 $(relmse "$tmp/relief-tessellate.exr" "$tmp/relief-tessellate-seed1.exr"), Cycles seed 0 vs 1 $(relmse "$tmp/cycles-0.exr" "$tmp/cycles-1.exr")"
echo "tessellate vs embree_grid (same micro-triangles): $(relmse "$tmp/relief-tessellate.exr" "$tmp/relief-embree_grid.exr")"
