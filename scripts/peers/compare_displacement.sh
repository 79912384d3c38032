#!/usr/bin/env bash
# True displacement, Relief against Blender Cycles, side by side in one run, on
# scenes/bench/bricks_image_plane.json: a 2 m plane displaced by the ambientCG Bricks061 height
# image (needs ../shared/data), 512 x 512, the same camera, lights, material, samples and bounces,
# and a 1-pixel box pixel filter in both (so that only what they render differs).
#
# Each renderer is run on a ladder of tessellations, from its default (1 px micro-edges) to one
# fine enough to be converged:
#   - Relief: adaptive 1 px (the default, whose micro-edges span up to 2.8 height texels here),
#     adaptive 0.5 px, and uniform level 2048 (0.31 px, half a height texel);
#   - Cycles: adaptive subdivision with dicing rates 1, 0.5, 0.25 and 0.125 px.
# Every rung is compared with the other renderer's finest rung. Two unbiased renders of the
# same image differ by (noise_relief + noise_cycles) / 2 in expectation, where each noise is
# the relMSE between two seeds of that renderer's finest rung; the "x noise" column is the
# relMSE over that expectation, so 1.0 means "equal within the noise of both" and the excess
# over 1 is systematic. Time and memory: the build (Relief: tessellation + BVH; Cycles: its sync
# up to the first sample), the whole render, and the process's peak resident memory from
# /usr/bin/time for both (Relief's own account of vertex data + Embree in brackets).
# Writes the picture of docs/displacement.md to $PICTURE (default out/displacement-vs-cycles.png).
# Usage: scripts/peers/compare_displacement.sh [spp] [threads]   (about 3 minutes at 64 spp)
set -euo pipefail
cd "$(dirname "$0")/../.."
spp=${1:-64}
threads=${2:-$(nproc)}
scene=scenes/bench/bricks_image_plane.json
data=${RELIEF_DATA:-../shared/data}
if [ ! -d "$data/textures/ambientCG_Bricks061_1K-JPG" ]; then
  echo "skipped: $scene needs the shared data (set RELIEF_DATA: the ambientCG Bricks061 set in textures/)"
  exit 0
fi
command -v blender > /dev/null || { echo "skipped: blender is not installed"; exit 0; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
relief=build/tools/relief

# relief_scene NAME METHOD TESSELLATION VALUE: a variant of the scene with an absolute height path.
relief_scene() {
  python3 - "$scene" "$tmp/$1.json" "$2" "$3" "$4" <<'PY'
import json, os, sys
src, dst, method, tess, value = sys.argv[1:]
s = json.load(open(src))
d = s["materials"]["bricks"]["detail"][0]
d["method"], d["tessellation"] = method, tess
if tess == "uniform":
    d["level"] = int(value)
else:
    d["edge_length"] = float(value)
d["height"]["texture"] = os.path.abspath(os.path.join(os.path.dirname(src), d["height"]["texture"]))
json.dump(s, open(dst, "w"))
PY
}
relmse() { "$relief" diff "$1" "$2" --layers beauty 2>&1 | awk '/^relMSE/ {print $2}'; }

declare -A build render memory label
run_relief() {  # NAME SEED
  local log
  log=$( { /usr/bin/time -f 'MAXRSS %M' "$relief" render "$tmp/$1.json" -o "$tmp/$1-s$2.exr" \
           --spp "$spp" --seed "$2" --threads "$threads" --filter box --no-png; } 2>&1)
  [ "$2" = 0 ] || return 0
  local micro tess bvh own
  micro=$(echo "$log" | sed -n 's/.*: \([0-9.]*\) M micro-triangles.*/\1 M/p')
  tess=$(echo "$log" | sed -n 's/.* levels [0-9-]*, \([0-9.]*\) s, .*/\1/p')
  bvh=$(echo "$log" | sed -n 's/.*; BVH \([0-9.]*\) s,.*/\1/p')
  own=$(echo "$log" | sed -n 's/.*, \([0-9.]*\) MiB of vertex data.* \([0-9.]*\) MiB (Embree).*/\1 \2/p' |
        awk '{printf "%.0f", $1 + $2}')
  build[$1]=$(awk -v a="$tess" -v b="$bvh" 'BEGIN {printf "%.2f", a + b}')
  render[$1]=$(echo "$log" | sed -n 's/^rendered .* in \([0-9.]*\) s .*/\1/p')
  memory[$1]="$(echo "$log" | awk '/^MAXRSS/ {printf "%.0f", $2 / 1024}') ($own)"
  label[$1]="$micro micro-triangles"
}
run_cycles() {  # NAME DICING SEED
  local log
  log=$( { /usr/bin/time -f 'MAXRSS %M' blender -b --factory-startup -P \
           scripts/peers/cycles_displacement.py -- "$tmp/$1-s$3.exr" "$spp" "$threads" "$3" "$2"; } 2>&1)
  [ "$3" = 0 ] || return 0
  local sync peak
  sync=$(echo "$log" | grep -m1 -o 'Time:[0-9:.]* | Mem:[^|]*| [^|]*| Sample 0/' |
         sed -n 's/Time:[0-9]*:\([0-9.]*\).*/\1/p')
  peak=$(echo "$log" | sed -n 's/.*(Peak \([0-9.]*\)M).*/\1/p' | sort -n | tail -1)
  build[$1]=$(awk -v s="$sync" 'BEGIN {printf "%.2f", s}')
  render[$1]=$(echo "$log" | sed -n 's/.*CYCLES_DISPLACEMENT seconds=\([0-9.]*\).*/\1/p')
  memory[$1]="$(echo "$log" | awk '/^MAXRSS/ {printf "%.0f", $2 / 1024}') (${peak%.*})"
  label[$1]="dicing $2 px"
}

relief_scene relief-1px tessellate adaptive 1.0
relief_scene relief-grid-1px embree_grid adaptive 1.0
relief_scene relief-0.5px tessellate adaptive 0.5
relief_scene relief-fine tessellate uniform 2048
relief_scene relief-grid-fine embree_grid uniform 2048
for name in relief-1px relief-grid-1px relief-0.5px relief-fine relief-grid-fine; do
  run_relief "$name" 0
done
run_relief relief-fine 1
for d in 1 0.5 0.25 0.125; do run_cycles "cycles-$d" "$d" 0; done
run_cycles cycles-0.125 0.125 1

noise_r=$(relmse "$tmp/relief-fine-s0.exr" "$tmp/relief-fine-s1.exr")
noise_c=$(relmse "$tmp/cycles-0.125-s0.exr" "$tmp/cycles-0.125-s1.exr")
expected=$(awk -v a="$noise_r" -v b="$noise_c" 'BEGIN {printf "%.6f", (a + b) / 2}')
echo "noise floors (relMSE between two seeds of the finest rung): Relief $noise_r, Cycles $noise_c;"
echo "two unbiased renders of one image differ by $expected"
echo
printf '| renderer, tessellation | | against | relMSE | x noise | build s | render s | peak RSS MiB (own account) |\n'
printf '|---|---|---|---|---|---|---|---|\n'
row() {  # NAME WHAT REFERENCE_NAME REFERENCE_LABEL
  local e
  e=$(relmse "$tmp/$1-s0.exr" "$tmp/$3-s0.exr")
  printf '| %s | %s | %s | %s | %s | %s | %s | %s |\n' "$2" "${label[$1]}" "$4" "$e" \
    "$(awk -v e="$e" -v x="$expected" 'BEGIN {printf "%.2f", e / x}')" "${build[$1]}" \
    "${render[$1]}" "${memory[$1]}"
}
row relief-1px "Relief tessellate, adaptive 1 px (default)" cycles-0.125 "Cycles 0.125 px"
row relief-grid-1px "Relief embree_grid, adaptive 1 px" cycles-0.125 "Cycles 0.125 px"
row relief-0.5px "Relief tessellate, adaptive 0.5 px" cycles-0.125 "Cycles 0.125 px"
row relief-fine "Relief tessellate, uniform 2048" cycles-0.125 "Cycles 0.125 px"
row relief-grid-fine "Relief embree_grid, uniform 2048" cycles-0.125 "Cycles 0.125 px"
for d in 1 0.5 0.25 0.125; do
  row "cycles-$d" "Cycles adaptive subdivision, $d px" relief-fine "Relief uniform 2048"
done

# The picture: a 200 x 200 crop (enlarged 2x) of both converged images, their |difference|
# (linear RGB summed, x 8, inferno), and on the same scale the noise alone (two Relief seeds)
# and each default against the other renderer's converged image.
picture=${PICTURE:-out/displacement-vs-cycles.png}
mkdir -p "$(dirname "$picture")"
font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
cut=(--cut 200x200+280+230 --resize 400x400)
tile() {  # EXR LABEL OUT
  oiiotool "$1" --ch R,G,B "${cut[@]}" --colorconvert linear sRGB \
    --text:x=10:y=30:size=22:color=0,0,0:font=$font "$2" -d uint8 -o "$3"
}
heat() {  # EXR REFERENCE LABEL OUT
  oiiotool "$1" --ch R,G,B "$2" --ch R,G,B --sub --abs --chsum --mulc 8 --clamp:min=0:max=1 \
    "${cut[@]}" --colormap inferno --text:x=10:y=30:size=22:color=1,1,1:font=$font "$3" \
    -d uint8 -o "$4"
}
ratio() { awk -v e="$(relmse "$1" "$2")" -v x="$expected" 'BEGIN {printf "%.2f", e / x}'; }
tile "$tmp/relief-fine-s0.exr" "Relief, level 2048" "$tmp/p1.png"
tile "$tmp/cycles-0.125-s0.exr" "Cycles, dicing 0.125 px" "$tmp/p2.png"
heat "$tmp/relief-fine-s0.exr" "$tmp/cycles-0.125-s0.exr" \
  "|difference| x8: $(ratio "$tmp/relief-fine-s0.exr" "$tmp/cycles-0.125-s0.exr")x noise" "$tmp/p3.png"
heat "$tmp/relief-fine-s1.exr" "$tmp/relief-fine-s0.exr" "two Relief seeds: noise alone" "$tmp/p4.png"
heat "$tmp/relief-1px-s0.exr" "$tmp/cycles-0.125-s0.exr" \
  "Relief default (1 px): $(ratio "$tmp/relief-1px-s0.exr" "$tmp/cycles-0.125-s0.exr")x" "$tmp/p5.png"
heat "$tmp/cycles-1-s0.exr" "$tmp/relief-fine-s0.exr" \
  "Cycles default (1 px): $(ratio "$tmp/cycles-1-s0.exr" "$tmp/relief-fine-s0.exr")x" "$tmp/p6.png"
oiiotool "$tmp"/p{1,2,3,4,5,6}.png --mosaic:pad=6 3x2 --resize 909x605 --nosoftwareattrib \
  --eraseattrib ".*" -o "$tmp/picture.png"
mv "$tmp/picture.png" "$picture"
echo
echo "picture: $picture"
