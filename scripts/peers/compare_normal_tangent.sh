#!/usr/bin/env bash
# The bump terminator, Relief against Blender Cycles: the Khronos NormalTangentTest model (needs
# ../shared/data) from the render-fidelity view (camera at (0, 0, 4.25), vertical fov 45 degrees),
# 512 x 512, a 1-pixel box filter, every material a Lambertian of reflectance 0.8 with the
# model's normal map, lit by a sun from normalize(-1, 1, 1) of 3 W/m^2, no sky, SPP samples.
# Cycles (scripts/peers/cycles_gltf_lambert.py) applies Chiang et al.'s bump shadowing term to
# every diffuse closure whose normal differs from the smooth one; Relief renders with
# `terminator: none` and `terminator: chiang`, point texture lookups (Cycles' Linear) and its
# default `bend` policy (Blender 3.4's fix).
#
# The normal-mapped slopes are the pixels whose `normal` layer differs from the one rendered
# without detail by more than about 5 degrees (|n - n0|_1 > 0.09). Over them the script prints
# each image's mean brightness and Relief's bias against Cycles, and the same over the whole
# image (relMSE too). Exits 1 when Relief with `chiang` is biased by more than 1 % on the slopes.
# Usage: scripts/peers/compare_normal_tangent.sh [SPP] [THREADS] [OUT_DIR]   (about a minute)
set -euo pipefail
cd "$(dirname "$0")/../.."
source scripts/peers/peers_lib.sh
spp=${1:-64}
threads=${2:-$(nproc)}
out=${3:-out/cycles-normal-tangent}
relief=${RELIEF:-build/tools/relief}
model=${RELIEF_DATA:-${RELIEF_SHARED_DIR:-../shared}/data}/gltf/NormalTangentTest/glTF/NormalTangentTest.gltf
peers_require_asset compare_normal_tangent.sh "$model" "the Khronos sample model"
peers_require_blender compare_normal_tangent.sh
peers_require_tools compare_normal_tangent.sh "$relief" oiiotool python3
mkdir -p "$out"
model=$(cd "$(dirname "$model")" && pwd)/$(basename "$model")
for terminator in none chiang; do
  python3 - "$out/scene-$terminator.json" "$model" "$terminator" <<'PY'
import json, math, os, sys
path, model, terminator = sys.argv[1:]
s = 1 / math.sqrt(3)
scene = {
    "version": 1,
    "comment": "scripts/peers/compare_normal_tangent.sh: NormalTangentTest, Lambert 0.8 with "
               "its normal map, a sun from normalize(-1, 1, 1).",
    "render": {"width": 512, "height": 512, "max_depth": 4, "filter": "box",
               "texture_filter": "point"},
    "cameras": [{"name": "front", "position": [0, 0, 4.25], "look_at": [0, 0, 0], "fov": 45}],
    "lights": [{"type": "sun", "direction": [s, -s, -s], "irradiance": 3}],
    "materials": {"lambert": {
        "bsdf": {"type": "diffuse", "reflectance": 0.8, "terminator": terminator},
        "double_sided": True,
        "detail": [{"type": "normal_map", "texture": {
            "texture": os.path.join(os.path.dirname(model), "NormalTangentTest_Normal.png")}}]}},
    "objects": [{"gltf": model, "materials": {"material 0": "lambert"}}],
}
json.dump(scene, open(path, "w"), indent=1)
PY
  "$relief" render "$out/scene-$terminator.json" -o "$out/relief-$terminator.exr" --spp "$spp" \
    --float --no-png --threads "$threads" -q
done
"$relief" render "$out/scene-none.json" -o "$out/relief-flat.exr" --detail none --spp 16 \
  --integrator aov --float --no-png --threads "$threads" -q
log="$out/cycles.log"
if ! blender -b --factory-startup --python-exit-code 1 -P scripts/peers/cycles_gltf_lambert.py -- "$out/scene-none.json" \
    "$model" 0.8 "$out/cycles.exr" "$spp" "$threads" 1 >"$log" 2>&1; then
  echo "compare_normal_tangent.sh: Cycles failed, see $log" >&2
  exit 1
fi

# The mask: 1 where the mapped normal is more than about 5 degrees from the unmapped one.
oiiotool "$out/relief-none.exr" --ch normal.X,normal.Y,normal.Z \
  "$out/relief-flat.exr" --ch normal.X,normal.Y,normal.Z --absdiff --chsum --subc 0.09 \
  --mulc 1e6 --clamp:min=0:max=1 -o "$out/slopes.exr"
avg() { oiiotool --stats "$1" | awk '/Stats Avg/ {print $3; exit}'; }  # channel 0
masked_mean() {  # IMAGE: mean green over the mask
  oiiotool "$1" --ch G "$out/slopes.exr" --mul -o "$out/masked.exr"
  awk -v a="$(avg "$out/masked.exr")" -v m="$(avg "$out/slopes.exr")" 'BEGIN {printf "%.5f", a / m}'
}
whole_mean() { oiiotool "$1" --ch G -o "$out/whole.exr"; avg "$out/whole.exr"; }
cycles_slopes=$(masked_mean "$out/cycles.exr")
cycles_whole=$(whole_mean "$out/cycles.exr")
echo "normal-mapped slopes: $(awk -v m="$(avg "$out/slopes.exr")" 'BEGIN {printf "%.1f", 100 * m}') % of the image"
printf '| render | slopes: mean | bias vs Cycles | whole image: mean | bias | relMSE vs Cycles |\n'
printf '|---|---|---|---|---|---|\n'
printf '| Cycles 3.4 | %s | | %s | | |\n' "$cycles_slopes" "$cycles_whole"
failed=0
for terminator in none chiang; do
  img=$out/relief-$terminator.exr
  slopes=$(masked_mean "$img")
  whole=$(whole_mean "$img")
  bias=$(awk -v r="$slopes" -v c="$cycles_slopes" 'BEGIN {printf "%+.2f", 100 * (r / c - 1)}')
  gap=$(relmse "$img" "$out/cycles.exr")
  printf '| Relief, terminator %s | %s | %s %% | %s | %s %% | %s |\n' "$terminator" "$slopes" "$bias" \
    "$whole" "$(awk -v r="$whole" -v c="$cycles_whole" 'BEGIN {printf "%+.2f", 100 * (r / c - 1)}')" \
    "$gap"
  if [ "$terminator" = chiang ] && awk -v b="$bias" 'BEGIN {exit !(b > 1 || b < -1)}'; then
    echo "compare_normal_tangent.sh: Relief with terminator chiang is $bias % off Cycles on the slopes" >&2
    failed=1
  fi
done
exit "$failed"
