#!/usr/bin/env bash
# The worked example of docs/bake.md: two high-poly "sculpts" made with `relief export` (a 32 x 16
# uv sphere displaced by 320 golf-ball dimples, and a quad displaced by a grid of rivets), each
# baked onto its low-poly mesh with `relief bake`, then compared in every mode against the
# sculpt itself with `relief compare` (the scene bake writes names the sculpt as `reference`).
# Writes OUT/{sphere,panel}/... and the pictures docs/images/bake-maps.png and
# docs/images/bake-modes.png.
# Usage: scripts/bake-example.sh [OUT_DIR] [SPP]   (about 3 minutes on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/bake-example}
spp=${2:-32}
relief=${RELIEF:-build/tools/relief}
font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
mkdir -p "$out"
label() {  # label IN OUT TEXT
  if [ -f "$font" ]; then
    oiiotool "$1" --text:x=10:y=26:size=20:color=1,1,1:font="$font" "$3" -o "$2"
  else
    cp "$1" "$2"
  fi
}
for pair in sphere panel; do
  mkdir -p "$out/$pair"
  if [ $pair = sphere ]; then
    detail='"pattern": "dimples", "scale": 0.05, "midlevel": 1, "level": 64'
    shape='{"shape": "sphere", "radius": 1, "resolution": 32, "material": "m"}'
    camera='[0, 0.5, 3.4]'
  else
    detail='"pattern": "bumps", "pattern_repeat": [6, 6, 0], "scale": 0.05, "midlevel": 0, "level": 384'
    shape='{"shape": "plane", "size": 2, "material": "m"}'
    camera='[0, 1.9, 2.6]'
  fi
  cat >"$out/$pair/sculpt.json" <<EOF
{"version": 1, "render": {"width": 320, "height": 320},
 "cameras": [{"position": $camera, "look_at": [0, 0, 0], "fov": 40}],
 "materials": {"m": {"bsdf": {"type": "diffuse", "reflectance": 0.7},
   "detail": [{"type": "displacement", $detail, "tessellation": "uniform"}]}},
 "objects": [$shape]}
EOF
  "$relief" export "$out/$pair/sculpt.json" -o "$out/$pair/high.gltf" --detail displacement
  "$relief" export "$out/$pair/sculpt.json" -o "$out/$pair/low.gltf" --detail none
  "$relief" bake "$out/$pair/high.gltf" "$out/$pair/low.gltf" -o "$out/$pair/baked" \
    --size 1024 --samples 4 --write-gltf
  "$relief" compare "$out/$pair/baked/scene.json" -o "$out/$pair/compare" --size 320x320 \
    --spp "$spp" --modes none,normal,bump,parallax,pom,displacement --elevations 45,10 \
    --camera framing --quiet
done

# The maps of the sphere: tangent-space normal, height, mask.
b=$out/sphere/baked
tmp=$(mktemp -d)
oiiotool "$b/normal.png" --resize 384x384 -o "$tmp/1.png"
oiiotool "$b/height.png" --ch 0,0,0 --resize 384x384 -o "$tmp/2.png"
oiiotool "$b/mask.png" --resize 384x384 -o "$tmp/3.png"
label "$tmp/1.png" "$tmp/s1.png" "normal.png"
label "$tmp/2.png" "$tmp/s2.png" "height.png"
label "$tmp/3.png" "$tmp/s3.png" "mask.png (red: misses)"
oiiotool --nosoftwareattrib "$tmp/s1.png" "$tmp/s2.png" "$tmp/s3.png" --mosaic:pad=4 3x1 \
  --eraseattrib ".*" -o docs/images/bake-maps.png
# The modes at the grazing view against the sculpt, for both pairs.
panels=()
for pair in sphere panel; do
  r=$out/$pair/compare/renders
  cam=$(ls "$r/mesh" | sed -n 's/^\(e10[^.]*\)\.png$/\1/p' | head -1)
  # The framing camera leaves a margin around the object: cut it away.
  if [ $pair = sphere ]; then cut=280x190+20+60; else cut=280x190+20+70; fi
  k=0
  for mode in mesh normal pom displacement; do
    oiiotool "$r/$mode/$cam.png" --cut "$cut" --resize 420x0 -o "$tmp/cut.png"
    label "$tmp/cut.png" "$tmp/$pair-$k.png" "$([ $mode = mesh ] && echo 'sculpt (reference)' || echo $mode)"
    k=$((k + 1))
  done
  panels+=("$tmp/$pair-0.png" "$tmp/$pair-1.png" "$tmp/$pair-2.png" "$tmp/$pair-3.png")
done
oiiotool --nosoftwareattrib "${panels[@]}" --mosaic:pad=4 4x2 --eraseattrib ".*" \
  -o docs/images/bake-modes.png
rm -rf "$tmp"
echo "wrote docs/images/bake-maps.png, docs/images/bake-modes.png; reports in $out/*/compare"
