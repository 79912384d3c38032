#!/usr/bin/env bash
# The map-based detail techniques, Relief against Blender Cycles, side by side in one run, on a
# 2 x 2 m brick plane: the ambientCG Bricks061 height image (1024 x 1024, needs ../shared/data)
# with depth D = 0.05 and midlevel 1 (the relief lies below the plane), its NormalGL normal map,
# a Lambertian reflectance of 0.8, a sun at 35 degrees elevation and a dim sky, seen from 60, 30
# and 10 degrees elevation, 512 x 512, a 1-pixel box filter in both renderers, SPP samples,
# 4 bounces. Modes: none, normal (Relief's normal_map; Cycles' Normal Map node), bump (Relief's
# bump_map; Cycles' Bump node) and displacement (adaptive 0.5 px in both).
#
# Like with like: Relief renders with `texture_filter: point` (bilinear, no MIP: Cycles'
# "Linear" image interpolation), its default `bend` policy (Blender 3.4's valid-reflection fix)
# and `terminator: chiang` on the diffuse BSDF (Blender 3.4 always applies that bump shadowing
# term to diffuse closures whose normal differs from the smooth one); its bump is `bump_map`
# with `step: cycles` (the Bump node's forward differences of the bilinear height over a whole
# pixel). TERMINATOR=none and BUMP_STEP=footprint (or analytic) render Relief's own variants
# instead, to show what each difference is worth; RELIEF_ARGS adds render options.
#
# For each camera and mode: relMSE(Relief, Cycles) at seed 1; the noise floor, the mean of the
# two renderers' seed-1-against-seed-2 relMSEs (what two unbiased renders of one image differ
# by); their ratio ("x noise": 1 is agreement within noise); and the technique's own error,
# relMSE(Relief mode, Relief displacement), which the renderer gap must be small against.
# Writes the images to OUT_DIR and a side-by-side picture of the 30-degree view. Exits 1 when a
# renderer gap is above its bound: relMSE 0.002 for normal and none, 0.005 for bump (a small
# fraction of each technique's own error against displacement, 0.04-0.18 here), and 3 times the
# noise floor for displacement (two unbiased renders of one image differ by the floor).
# Usage: scripts/peers/compare_detail.sh [SPP] [THREADS] [OUT_DIR]   (about 6 minutes at 64 spp)
set -euo pipefail
cd "$(dirname "$0")/../.."
source scripts/peers/peers_lib.sh
spp=${1:-64}
threads=${2:-$(nproc)}
out=${3:-out/cycles-detail}
relief=${RELIEF:-build/tools/relief}
textures=${RELIEF_DATA:-${RELIEF_SHARED_DIR:-../shared}/data}/textures/ambientCG_Bricks061_1K-JPG
peers_require_asset compare_detail.sh "$textures" "the ambientCG Bricks061 set"
peers_require_blender compare_detail.sh
peers_require_tools compare_detail.sh "$relief" oiiotool python3
mkdir -p "$out"
scene="$out/brick_detail.json"
python3 - "$scene" "$(cd "$textures" && pwd)" "${TERMINATOR:-chiang}" "${BUMP_STEP:-cycles}" <<'PY'
import json, math, sys
path, textures, terminator, bump_step = sys.argv[1:]
sun_elevation, sun_azimuth = math.radians(35.0), math.radians(140.0)
to_sun = [math.cos(sun_elevation) * math.sin(sun_azimuth), math.sin(sun_elevation),
          math.cos(sun_elevation) * math.cos(sun_azimuth)]
cameras = []
for elevation in (60, 30, 10):
    e = math.radians(elevation)
    cameras.append({"name": "e%d" % elevation, "fov": 40, "look_at": [0, 0, 0],
                    "position": [0.8 * math.cos(e), 2.8 * math.sin(e), 2.8 * math.cos(e)]})
scene = {
    "version": 1,
    "comment": "scripts/peers/compare_detail.sh: the brick plane of the Cycles comparison of "
               "the map-based detail techniques.",
    "render": {"width": 512, "height": 512, "max_depth": 4, "filter": "box",
               "texture_filter": "point"},
    "cameras": cameras,
    "lights": [
        {"type": "sun", "direction": [-c for c in to_sun], "irradiance": 3,
         "angular_diameter": 0.53},
        {"type": "environment", "radiance": 0.25},
    ],
    "materials": {"bricks": {
        "bsdf": {"type": "diffuse", "reflectance": 0.8, "terminator": terminator},
        "detail": [
            {"type": "displacement", "method": "tessellate", "tessellation": "adaptive",
             "edge_length": 0.5,
             "height": {"texture": textures + "/Bricks061_1K-JPG_Displacement.jpg"},
             "scale": 0.05, "midlevel": 1.0},
            {"type": "normal_map",
             "texture": {"texture": textures + "/Bricks061_1K-JPG_NormalGL.jpg"}},
            {"type": "bump_map", "step": bump_step,
             "height": {"texture": textures + "/Bricks061_1K-JPG_Displacement.jpg"},
             "scale": 0.05, "midlevel": 1.0},
        ]}},
    "objects": [{"name": "plane", "shape": "plane", "size": 2, "material": "bricks"}],
}
json.dump(scene, open(path, "w"), indent=1)
PY

cameras=(e60 e30 e10)
modes=(none normal bump displacement)
for cam in "${cameras[@]}"; do
  for mode in "${modes[@]}"; do
    for seed in 1 2; do
      echo "compare_detail.sh: $cam $mode seed $seed" >&2
      "$relief" render "$scene" -o "$out/relief-$cam-$mode-$seed.exr" --spp "$spp" \
        --seed "$seed" --camera "$cam" --detail "$mode" --float --no-png --threads "$threads" -q \
        ${RELIEF_ARGS:-}
      log="$out/cycles-$cam-$mode-$seed.log"
      if ! blender -b --factory-startup --python-exit-code 1 -P scripts/peers/cycles_detail.py -- "$scene" "$mode" \
          "$cam" "$out/cycles-$cam-$mode-$seed.exr" "$spp" "$threads" "$seed" >"$log" 2>&1; then
        echo "compare_detail.sh: Cycles failed, see $log" >&2
        exit 1
      fi
    done
  done
done

failed=0
printf '| camera | mode | relMSE Relief vs Cycles | noise floor | x noise | technique error (vs displacement) |\n'
printf '|---|---|---|---|---|---|\n'
for cam in "${cameras[@]}"; do
  for mode in "${modes[@]}"; do
    r=$out/relief-$cam-$mode c=$out/cycles-$cam-$mode
    gap=$(relmse "$r-1.exr" "$c-1.exr")
    floor=$(awk -v a="$(relmse "$r-1.exr" "$r-2.exr")" -v b="$(relmse "$c-1.exr" "$c-2.exr")" \
            'BEGIN {printf "%.6f", (a + b) / 2}')
    technique=$(relmse "$r-1.exr" "$out/relief-$cam-displacement-2.exr")
    printf '| %s | %s | %s | %s | %s | %s |\n' "$cam" "$mode" "$gap" "$floor" \
      "$(awk -v g="$gap" -v f="$floor" 'BEGIN {printf "%.2f", g / f}')" "$technique"
    case $mode in
      bump) bound=0.005 ;;
      displacement) bound=$(awk -v f="$floor" 'BEGIN {printf "%.8f", 3 * f}') ;;
      *) bound=0.002 ;;
    esac
    if awk -v g="$gap" -v b="$bound" 'BEGIN {exit !(g > b)}'; then
      echo "compare_detail.sh: $cam $mode: relMSE $gap against Cycles is above $bound" >&2
      failed=1
    fi
  done
done

# The picture: the 30-degree view, Relief over Cycles, one column per mode, with the
# |difference| (x 8) below.
font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
tiles=()
for row in relief cycles diff; do
  for mode in "${modes[@]}"; do
    tile="$out/tile-$row-$mode.png"
    if [ "$row" = diff ]; then
      oiiotool "$out/relief-e30-$mode-1.exr" --ch R,G,B "$out/cycles-e30-$mode-1.exr" --ch R,G,B \
        --sub --abs --chsum --mulc 8 --clamp:min=0:max=1 --resize 256x256 --colormap inferno \
        --text:x=8:y=24:size=18:color=1,1,1:font=$font "|difference| x8, $mode" -d uint8 -o "$tile"
    else
      oiiotool "$out/$row-e30-$mode-1.exr" --ch R,G,B --resize 256x256 --colorconvert linear sRGB \
        --text:x=8:y=24:size=18:color=1,1,1:font=$font "$row, $mode" -d uint8 -o "$tile"
    fi
    tiles+=("$tile")
  done
done
oiiotool "${tiles[@]}" --mosaic:pad=4 4x3 --nosoftwareattrib --eraseattrib ".*" \
  -o "$out/picture.png"
echo
echo "picture: $out/picture.png"
exit "$failed"
