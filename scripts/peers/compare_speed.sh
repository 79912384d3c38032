#!/usr/bin/env bash
# Measures, side by side in one run, Relief's path tracer against raw Embree traversal of the
# same rays (relief bench), Embree's tutorial path tracer (embree-tools: pathtracer --benchmark)
# and Blender Cycles on the CPU, on scenes/bench/flat.json and dense.json: 512x512, 16 spp,
# path depth 8, same thread count. Each figure is the best of its runs: Relief best of 3
# renders, the tutorial its fastest of 3 frames (BENCHMARK_RENDER_MAX frames/s), Cycles best of
# 2 renders. Needs: build/tools/relief, embree-tools, blender.
# Usage: scripts/peers/compare_speed.sh [threads]
set -euo pipefail
cd "$(dirname "$0")/../.."
threads=${1:-$(nproc)}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
relief=build/tools/relief
printf '| scene | triangles | Relief render s | Relief rays/s | raw Embree rays/s, one by one | ratio | raw, in Relief'"'"'s packets | ratio | Embree pathtracer s/frame | Cycles s | Relief BVH s |\n'
printf '|---|---|---|---|---|---|---|---|---|---|---|\n'
for kind in flat dense; do
  res=1; [ "$kind" = dense ] && res=1000
  out=$("$relief" bench "scenes/bench/$kind.json" --threads "$threads" --repeats 3 -q 2>&1)
  tris=$(echo "$out" | sed -n 's/^scene .*(\(.*\) triangles)/\1/p')
  pt=$(echo "$out" | awk '/^path tracer/ {print $3, $5 " " $6}')
  raw=$(echo "$out" | awk '/^raw Embree/ {print $5 " " $6}')
  ratio=$(echo "$out" | awk '/^ratio +[0-9]/ {print $2}')
  packets=$(echo "$out" | awk '/^raw, as packets/ {print $6 " " $7}')
  packet_ratio=$(echo "$out" | awk '/^ratio +[0-9]/ {print $9}')
  bvh=$("$relief" render "scenes/bench/$kind.json" -o "$tmp/$kind.exr" --threads "$threads" --spp 1 2>&1 |
        sed -n 's/.*(BVH \([0-9.]*\) s.*/\1/p')
  fps=$(pathtracer --triangle-plane -4 0 -4 8 0 0 0 0 8 $res $res --triangle-sphere 0 1 0 1 45 \
        --directionallight -1 -1 -1 3 3 3 --ambientlight 0.5 0.5 0.5 --vp 0 2 5 --vi 0 0.5 0 \
        --vu 0 1 0 --fov 40 --size 512 512 --spp 16 --max-path-length 8 --threads "$threads" \
        --benchmark 1 3 -o "$tmp/embree.ppm" 2>&1 | awk '/^BENCHMARK_RENDER_MAX / {print $2}')
  embree=$(awk -v f="$fps" 'BEGIN {printf "%.3f", 1.0 / f}')
  cycles=
  for run in 1 2; do
    c=$(blender -b --factory-startup -P scripts/peers/cycles_bench.py -- "$kind" "$threads" 2>&1 |
        sed -n 's/.*seconds=\([0-9.]*\).*/\1/p')
    cycles=$(awk -v a="$cycles" -v b="$c" 'BEGIN {print (a == "" || b + 0 < a + 0) ? b : a}')
  done
  printf '| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n' "$kind" "$tris" "${pt%% *}" \
    "${pt#* }" "$raw" "$ratio" "$packets" "$packet_ratio" "$embree" "$cycles" "$bvh"
done
