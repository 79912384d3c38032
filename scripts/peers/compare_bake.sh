#!/usr/bin/env bash
# relief bake against Blender Cycles' "Selected to Active" tangent-space normal bake, on two pairs
# built here with `relief export`: a bumpy sphere (a 32 x 16 uv sphere displaced by 16 x 8 round
# bumps) and a riveted panel (a quad with 8 x 8 bumps). Both bakers get the same cage (Relief's
# reach, as extrusion and twice it as ray distance) and bake SIZE x SIZE maps; Blender's tangents
# are its own MikkTSpace of the imported LOW, Relief's the file's.
#
# Over the texels that LOW covers fully, two texels away from island borders (`relief diff
# --normal-map --mask --erode 2`), the script prints the angles between the two maps and exits 1
# when the median reaches 0.5 degrees or the p99 3 degrees. Then it renders each LOW with each bake in Relief against HIGH
# (`relief compare`, mode normal) and prints both interior relMSEs: the synced basis must be at
# least as close.
# Exits 77 (skipped) without Blender, and when Blender's bake comes back as a constant image
# (what Debian's Blender, built without OpenImageDenoise, returns with denoising on).
# Usage: scripts/peers/compare_bake.sh [SIZE] [THREADS] [OUT_DIR]   (about a minute)
set -euo pipefail
cd "$(dirname "$0")/../.."
source scripts/peers/peers_lib.sh
size=${1:-512}
threads=${2:-$(nproc)}
out=${3:-out/cycles-bake}
relief=${RELIEF:-build/tools/relief}
peers_require_blender compare_bake.sh
peers_require_tools compare_bake.sh "$relief" oiiotool python3
mkdir -p "$out"
out=$(cd "$out" && pwd)
status=0
for pair in sphere panel; do
  if [ $pair = sphere ]; then
    shape='{"shape": "sphere", "radius": 1, "resolution": 32, "material": "m"}'
    repeat='[16, 8, 0]' level=24 camera='[0, 0.8, 3.2]'
  else
    shape='{"shape": "plane", "size": 2, "material": "m"}'
    repeat='[8, 8, 0]' level=256 camera='[0, 2.2, 2.2]'
  fi
  cat >"$out/$pair.json" <<EOF
{"version": 1, "render": {"width": 256, "height": 256},
 "cameras": [{"position": $camera, "look_at": [0, 0, 0], "fov": 40}],
 "materials": {"m": {"bsdf": {"type": "diffuse", "reflectance": 0.7},
   "detail": [{"type": "displacement", "pattern": "bumps", "pattern_repeat": $repeat,
               "scale": 0.04, "midlevel": 0, "tessellation": "uniform", "level": $level}]}},
 "objects": [$shape]}
EOF
  "$relief" export "$out/$pair.json" -o "$out/$pair-high.gltf" --detail displacement >/dev/null
  "$relief" export "$out/$pair.json" -o "$out/$pair-low.gltf" --detail none >/dev/null
  "$relief" bake "$out/$pair-high.gltf" "$out/$pair-low.gltf" -o "$out/$pair-relief" \
    --size "$size" --samples 4 --bits 16 -q
  reach=$(python3 -c "import json; print(json.load(open('$out/$pair-relief/bake.json'))['front'])")
  blender -b --factory-startup -P scripts/peers/cycles_bake.py -- "$out/$pair-high.gltf" \
    "$out/$pair-low.gltf" "$out/$pair-blender.ppm" "$size" "$reach" \
    "$(python3 -c "print(2 * $reach)")" 16 "$threads" >"$out/$pair-blender.log" 2>&1 ||
    { echo "compare_bake.sh: Blender failed, see $out/$pair-blender.log" >&2; exit 2; }
  mkdir -p "$out/$pair-blender"
  oiiotool "$out/$pair-blender.ppm" -d uint16 -o "$out/$pair-blender/normal.png"
  if oiiotool "$out/$pair-blender/normal.png" --printstats | grep -q "Constant: Yes"; then
    echo "compare_bake.sh: skipped: Blender's bake of $pair is a constant image (Cycles baked" \
      "no pixels; see $out/$pair-blender.log)" >&2
    exit 77
  fi
  line=$("$relief" diff "$out/$pair-relief/normal.png" "$out/$pair-blender/normal.png" \
    --normal-map --mask "$out/$pair-relief/mask.png" --erode 2 --json)
  median=$(echo "$line" | sed -n 's/.*"median": \([0-9.e+-]*\).*/\1/p')
  p99=$(echo "$line" | sed -n 's/.*"p99": \([0-9.e+-]*\).*/\1/p')
  echo "$pair: Relief's bake against Blender's: $line"
  python3 -c "import sys; sys.exit(0 if $median < 0.5 and $p99 < 3.0 else 1)" || status=1
  # The same scene with Blender's map in place of Relief's, both measured against HIGH.
  cp "$out/$pair-relief/height.exr" "$out/$pair-blender/"
  cp "$out/$pair-relief/scene.json" "$out/$pair-blender/scene.json"
  for baker in relief blender; do
    "$relief" compare "$out/$pair-$baker/scene.json" -o "$out/$pair-$baker-compare" \
      --size 192x192 --spp 32 --modes normal --elevations 60,30 --quiet >/dev/null
  done
  python3 - "$out/$pair-relief-compare/metrics.json" "$out/$pair-blender-compare/metrics.json" \
    "$pair" <<'PY' || status=1
import json, sys
def interior(path):
    rows = [r for r in json.load(open(path))["rows"]
            if r["mode"] == "normal" and r["region"] == "interior" and r["metric"] == "relmse"]
    return sum(r["value"] for r in rows) / len(rows)
relief, blender = interior(sys.argv[1]), interior(sys.argv[2])
print(f"{sys.argv[3]}: rendered against HIGH, interior relMSE: Relief's bake {relief:.5f}, "
      f"Blender's {blender:.5f} (Relief's closer by {(blender - relief) / blender * 100:.1f} %)")
sys.exit(0 if relief <= blender else 1)
PY
done
exit $status
