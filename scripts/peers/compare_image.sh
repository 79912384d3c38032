#!/usr/bin/env bash
# Relief's path tracer against Blender Cycles on the same scene (scenes/bench/flat.json: a
# Lambert floor and sphere, a sun, a constant sky; sun shadow, sky occlusion and inter-reflection
# between the two objects). Both render the same vertices and normals (scripts/peers/
# cycles_image.py builds Relief's shapes), with a 1-pixel box filter, SPP samples, two seeds
# each. Prints, for the four pairs, relMSE at full resolution and over 8x8-pixel block means
# (where noise is 64 times smaller and a bias stands out), and each image's mean colour.
# Without bias, relMSE(Relief, Cycles) is about the mean of the two same-renderer relMSEs.
# Writes the images, the error heat map and a side-by-side PNG (Relief | Cycles | error) to
# OUT_DIR. Needs build/tools/relief (or $RELIEF), blender (exit 77 without it: ctest's skip) and
# oiiotool. ctest runs it at 128 spp (test peers_cycles_image).
# Usage: scripts/peers/compare_image.sh [SPP] [THREADS] [OUT_DIR] [SCENE]
# (RELIEF_ARGS: more options for relief render, e.g. RELIEF_ARGS="--normal-policy leave".)
set -euo pipefail
cd "$(dirname "$0")/../.."
source scripts/peers/peers_lib.sh
spp=${1:-256}
threads=${2:-$(nproc)}
out=${3:-out/cycles-image}
scene=${4:-scenes/bench/flat.json}
relief=${RELIEF:-build/tools/relief}
peers_require_blender compare_image.sh
peers_require_tools compare_image.sh "$relief" oiiotool
mkdir -p "$out"

for seed in 1 2; do
  "$relief" render "$scene" -o "$out/relief-$seed.exr" --spp "$spp" --seed "$seed" \
    --filter box --float --threads "$threads" -q ${RELIEF_ARGS:-}
  rc=0
  blender -b --factory-startup -P scripts/peers/cycles_image.py -- "$scene" \
    "$out/cycles-$seed.exr" "$spp" "$threads" "$seed" >"$out/cycles-$seed.log" 2>&1 || rc=$?
  if [ "$rc" -eq 2 ]; then  # a scene cycles_image.py cannot build: its message names the place
    grep -m1 "^$scene: " "$out/cycles-$seed.log" >&2
    exit 2
  elif [ "$rc" -ne 0 ]; then
    echo "compare_image.sh: Cycles failed, see $out/cycles-$seed.log" >&2
    exit 1
  fi
  for who in relief cycles; do
    # 8x8 block means: a box filter one output pixel wide averages each block.
    oiiotool "$out/$who-$seed.exr" --ch R,G,B --resize:filter=box "{TOP.width/8}x{TOP.height/8}" \
      -o "$out/$who-$seed-blocks.exr"
  done
done

mean() { oiiotool --stats "$1" | awk '/Stats Avg/ {printf "%.4f %.4f %.4f", $3, $4, $5}'; }  # R, G, B come first

printf '| pair | relMSE, full resolution | relMSE, 8x8 block means |\n|---|---|---|\n'
declare -A blocks
for pair in "relief-1 relief-2" "cycles-1 cycles-2" "relief-1 cycles-1" "relief-2 cycles-2"; do
  set -- $pair
  blocks[$1-$2]=$(relmse "$out/$1-blocks.exr" "$out/$2-blocks.exr")
  printf '| %s vs %s | %s | %s |\n' "$1" "$2" "$(relmse "$out/$1.exr" "$out/$2.exr")" \
    "${blocks[$1-$2]}"
done
printf '\n| image | mean R G B |\n|---|---|\n'
for who in relief-1 relief-2 cycles-1 cycles-2; do
  printf '| %s | %s |\n' "$who" "$(mean "$out/$who.exr")"
done

# The verdict: each Relief-Cycles block relMSE over what noise alone gives (the mean of the two
# same-renderer ones). About 1 when they agree; with Cycles tracing one bounce more than Relief
# (the off-by-one of max_bounces) it was 3.8 and 4.1 at 256 spp. Above 1.5 the script fails.
verdict=$(awk -v rr="${blocks[relief-1-relief-2]}" -v cc="${blocks[cycles-1-cycles-2]}" \
  -v a="${blocks[relief-1-cycles-1]}" -v b="${blocks[relief-2-cycles-2]}" \
  'BEGIN { f = (rr + cc) / 2; printf "%.2f %.2f", a / f, b / f }')
printf '\nblock relMSE, Relief vs Cycles, over noise alone: %s (1 = they differ by noise only)\n' \
  "${verdict/ / and }"

"$relief" diff "$out/relief-1.exr" "$out/cycles-1.exr" --layers beauty -o "$out/error.exr" >/dev/null
for who in relief-1 cycles-1; do
  oiiotool "$out/$who.exr" --ch R,G,B --colorconvert linear sRGB -d uint8 -o "$out/$who.png"
done
oiiotool "$out/relief-1.png" "$out/cycles-1.png" "$out/error.png" --ch R,G,B --mosaic 3x1 \
  -o "$out/side-by-side.png"
echo "images: $out/side-by-side.png (Relief | Cycles | |Relief - Cycles|)" >&2
if awk -v v="$verdict" 'BEGIN { split(v, r, " "); exit !(r[1] > 1.5 || r[2] > 1.5) }'; then
  echo "compare_image.sh: Relief and Cycles differ by more than their noise" >&2
  exit 1
fi
