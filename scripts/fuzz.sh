#!/usr/bin/env bash
# scripts/fuzz.sh [SECONDS]: builds the libFuzzer targets (fuzz/, clang-14, address and
# undefined-behaviour sanitizers) in build-fuzz/ and runs each for SECONDS (default 60) on its
# corpus: build-fuzz/corpus/NAME (kept between runs, grows) seeded from the tests' fixtures.
# A crash, a sanitizer report, an uncaught exception, a leak, a hang (> 60 s on one input) or
# an input that needs > 4 GB fails the run; the reproducer is kept in build-fuzz/findings/
# and named in the output (replay it with: build-fuzz/fuzz/NAME FILE).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
build="${FUZZ_BUILD:-build-fuzz}"
jobs="$(nproc)"
targets=(fuzz_scene_file fuzz_gltf fuzz_mesh_file fuzz_texture fuzz_compare_unit)

cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++-14 -DRELIEF_FUZZ=ON -DRELIEF_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j "$jobs" --target relief_fuzzers

# Seeds: what the tests feed the same readers.
seeds="$build/seeds"
rm -rf "$seeds"
mkdir -p "$seeds"/{fuzz_scene_file,fuzz_gltf,fuzz_mesh_file,fuzz_texture,fuzz_compare_unit} "$build/findings"
# Scenes that build a procedural map above the default 1024^2 are left out: under the
# sanitizers and the fuzzer's instrumentation that alone takes 10 s or more (0.8 s in a
# Release build), which would leave the fuzzer little time for anything else.
find scenes tests/fixtures -name '*.json' -size -64k | while read -r f; do
  grep -qE '"pattern_resolution": *[0-9]{4,}' "$f" && continue
  cp "$f" "$seeds/fuzz_scene_file/"
done
find tests/fixtures -name '*.gltf' -o -name '*.glb' | while read -r f; do
  cp "$f" "$seeds/fuzz_gltf/$(echo "$f" | tr / _)"
done
find tests/fixtures -name '*.obj' -o -name '*.ply' | while read -r f; do
  cp "$f" "$seeds/fuzz_mesh_file/$(echo "$f" | tr / _)"
done
find tests/fixtures -name '*.png' -size -64k | while read -r f; do
  cp "$f" "$seeds/fuzz_texture/$(echo "$f" | tr / _)"
done
for ext in exr tif jpg hdr; do
  oiiotool --pattern checker:width=4:height=4 16x16 3 -o "$seeds/fuzz_texture/checker.$ext"
done
# A unit as relief compare writes it: beauty, alpha and the normal layer, zip-compressed.
oiiotool --pattern constant:color=0.5,0.4,0.3,1,0,0,1 16x16 7 \
  --chnames R,G,B,A,normal.X,normal.Y,normal.Z --compression zip \
  -o "$seeds/fuzz_compare_unit/unit.exr"
oiiotool --pattern constant:color=0.5,0.4,0.3,1,0,0,1 16x16 7 \
  --chnames R,G,B,A,normal.X,normal.Y,normal.Z -d half --compression piz \
  -o "$seeds/fuzz_compare_unit/unit_half.exr"

# new_delete_type_mismatch: OpenImageIO 2.4's TextureSystem::destroy trips it inside the
# library (as in `make sanitize`); everything else, leaks included, is reported.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:new_delete_type_mismatch=0}"
# Leaks inside the libraries, each with its reason there.
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/tests/sanitizers/lsan.supp}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
status=0
summary="$build/fuzz-summary.txt"
printf '%-18s %8s %10s %8s %8s %6s\n' target seconds executions corpus coverage result \
  >"$summary"
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  mkdir -p "$corpus"
  log="$build/$t.log"
  echo "fuzz: $t for ${seconds} s (log: $log)"
  rc=0
  "$build/fuzz/$t" -max_total_time="$seconds" -timeout=60 -rss_limit_mb=4096 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$build/findings/$t-" \
    "$corpus" "$seeds/$t" >"$log" 2>&1 || rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  cov=$(echo "$last" | grep -o 'cov: [0-9]*' | grep -o '[0-9]*' || echo '?')
  size=$(find "$corpus" -type f | wc -l)
  result=ok
  if [ "$rc" -ne 0 ]; then
    result=FAILED
    status=1
    echo "fuzz: $t FAILED (exit $rc); the end of its log:" >&2
    tail -40 "$log" >&2
    grep -h 'Test unit written to' "$log" >&2 || true
  fi
  printf '%-18s %8s %10s %8s %8s %6s\n' "$t" "$seconds" "${execs:-0}" "$size" "$cov" \
    "$result" >>"$summary"
done
cat "$summary"
exit "$status"
