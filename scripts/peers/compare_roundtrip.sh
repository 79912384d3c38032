#!/usr/bin/env bash
# A Blender round trip: a scene built in Blender 3.4 (scripts/peers/blender_roundtrip.py: a floor
# with a checker tiled 4 x 4 through a Mapping node times a colour attribute, a sun of 3 W/m^2
# and a 150 W point light, a camera, a black world) is rendered by Cycles and exported to glTF;
# Relief renders the export as a user would (`relief render scene.gltf`, the glTF's camera and
# lights, with Cycles' 1-pixel box filter and Linear lookups). The export requires
# KHR_texture_transform and KHR_lights_punctual and carries COLOR_0.
#
# Prints Relief's mean against Cycles' per channel, over the image and over the floor's four
# corners (each with its own vertex colour), and the median and 90th percentile of the 8 x 8
# block differences. Exits 1 when a mean is off by more than 10 % or the block p90 exceeds 15 %.
# The bounds hold the differences of the two materials, not of the import: Cycles' Principled
# BSDF (its diffuse with retro-reflection, multiple-scattering GGX) against glTF's BRDF, 3-6 %
# darker in Relief at 64 spp, and noise. They catch what the test is for: lights read in the
# wrong units (683x), an ignored texture transform (the checker's squares 4x larger: the block
# p90 rises above 30 %) and ignored vertex colours (corners off by up to 40 %).
# Usage: scripts/peers/compare_roundtrip.sh [SPP] [THREADS] [OUT_DIR]   (about a minute)
set -euo pipefail
cd "$(dirname "$0")/../.."
source scripts/peers/peers_lib.sh
spp=${1:-64}
threads=${2:-$(nproc)}
out=${3:-out/blender-roundtrip}
relief=${RELIEF:-build/tools/relief}
python=${PYTHON:-/usr/bin/python3}
peers_require_blender compare_roundtrip.sh
peers_require_tools compare_roundtrip.sh "$relief" oiiotool "$python"
mkdir -p "$out"
out=$(cd "$out" && pwd)
blender -b --factory-startup -P scripts/peers/blender_roundtrip.py -- "$out" "$spp" "$threads" \
  >"$out/blender.log" 2>&1 || { tail -20 "$out/blender.log"; echo "compare_roundtrip.sh: Blender failed" >&2; exit 2; }
read -r width height <"$out/settings.txt"
"$relief" render "$out/scene.gltf" -o "$out/relief.exr" --width "$width" --height "$height" \
  --spp "$spp" --max-depth 4 --filter box --texture-filter point --float --threads "$threads" -q
oiiotool --nosoftwareattrib "$out/cycles.exr" --ch R,G,B "$out/relief.exr" --ch R,G,B --mosaic 2x1 \
  --colorconvert linear sRGB -o "$out/cycles-relief.png"
"$python" - "$out" <<'PY'
import sys
import numpy as np
import OpenImageIO as oiio

out = sys.argv[1]


def read(name):
    image = oiio.ImageInput.open(out + "/" + name)
    pixels = image.read_image(0, 0, 0, 3, "float")
    image.close()
    return pixels


cycles, relief = read("cycles.exr"), read("relief.exr")
failed = []
ratio = relief.mean(axis=(0, 1)) / cycles.mean(axis=(0, 1))
print("image mean, Relief / Cycles (R, G, B): %.3f %.3f %.3f" % tuple(ratio))
if np.any(np.abs(ratio - 1) > 0.10):
    failed.append("the image mean")
corners = {"near left (1, 0.6, 0.6)": (190, 220, 40, 90), "near right (0.6, 1, 0.6)": (190, 220, 230, 280),
           "far left (1, 1, 1)": (95, 110, 95, 125), "far right (0.6, 0.6, 1)": (95, 110, 200, 225)}
for name, (y0, y1, x0, x1) in corners.items():
    r = relief[y0:y1, x0:x1].mean(axis=(0, 1)) / cycles[y0:y1, x0:x1].mean(axis=(0, 1))
    print("%-26s %.3f %.3f %.3f" % ((name,) + tuple(r)))
    if np.any(np.abs(r - 1) > 0.10):
        failed.append(name)
b = 8
h, w = cycles.shape[0] // b * b, cycles.shape[1] // b * b
blocks = lambda im: im[:h, :w].reshape(h // b, b, w // b, b, 3).mean(axis=(1, 3))
cb, rb = blocks(cycles), blocks(relief)
lit = cb.mean(axis=2) > 0.01
rel = np.abs(rb - cb) / (cb + 1e-3)
p50, p90 = np.median(rel[lit]), np.percentile(rel[lit], 90)
print("8x8 blocks: median difference %.3f, p90 %.3f" % (p50, p90))
if p90 > 0.15:
    failed.append("the blocks' p90")
print("images: " + out + "/cycles-relief.png (Cycles left, Relief right)")
if failed:
    print("compare_roundtrip.sh: FAILED: " + ", ".join(failed))
    sys.exit(1)
PY
