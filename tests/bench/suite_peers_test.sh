#!/usr/bin/env bash
# `relief bench --suite` with its peers beside it: every row that has a Cycles peer (the brick
# plane without detail, with the normal map, bump and displacement; the glTF asset; flat; dense)
# gets Cycles' sampling time, not "-", and flat and dense get Embree's tutorial's when
# `pathtracer` is installed. POM has no Cycles equivalent and keeps "-". The suite's stderr is
# shown (a failing peer says why there). One round at 1 spp (Cycles renders the scenes' own
# 512 x 512), about 30 s.
#   tests/bench/suite_peers_test.sh RELIEF   (RELIEF_DATA: the shared data folder)
# Skipped (77) without Blender or the shared brick textures.
set -euo pipefail
relief=$1
command -v blender > /dev/null || { echo "skipped: blender is not installed"; exit 77; }
if [ ! -d "${RELIEF_DATA:-}/textures/ambientCG_Bricks061_1K-JPG" ]; then
  echo "skipped: RELIEF_DATA (${RELIEF_DATA:-unset}) does not hold the ambientCG Bricks061 set"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$relief" bench --suite --repeats 1 --width 16 --height 16 --spp 1 -q > "$tmp/table.md" 2> "$tmp/err"
cat "$tmp/table.md"
status=0
# The value of column $2 (1-based, between the pipes) of the row that starts with $1.
cell() { awk -F'|' -v row="$1" -v col="$2" 'index($0, row) == 1 { gsub(/ /, "", $(col + 1)); print $(col + 1) }' "$tmp/table.md"; }
number='^[0-9]+\.[0-9]+$'
for row in "| bricks_detail.json | none |" "| bricks_detail.json | normal |" \
           "| bricks_detail.json | bump |" "| bricks_detail.json | displacement |" \
           "| gltf_mirror.json | as authored |" "| flat.json | as authored |" \
           "| dense.json | as authored |"; do
  cycles=$(cell "$row" 9)
  if ! [[ $cycles =~ $number ]]; then
    echo "FAIL: no Cycles time in the row $row (got '$cycles')"
    status=1
  fi
done
pom=$(cell "| bricks_detail.json | pom |" 9)
if [ "$pom" != "-" ]; then
  echo "FAIL: POM has no Cycles equivalent, yet its row has '$pom'"
  status=1
fi
if command -v pathtracer > /dev/null; then
  for row in "| flat.json | as authored |" "| dense.json | as authored |"; do
    tutorial=$(cell "$row" 11)
    if ! [[ $tutorial =~ $number ]]; then
      echo "FAIL: no Embree tutorial time in the row $row (got '$tutorial')"
      status=1
    fi
  done
fi
if [ -s "$tmp/err" ]; then
  echo "stderr:"
  cat "$tmp/err"
fi
[ $status -eq 0 ] && echo "PASS: every peer's time is beside Relief's"
exit $status
