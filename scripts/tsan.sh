#!/usr/bin/env bash
# scripts/tsan.sh: the ThreadSanitizer build (`make tsan`). Builds Relief with
# -fsanitize=thread into build-tsan/ and runs the render and compare tests (ctest label
# `render`; the peers' comparisons with Blender are left out) with every race reported.
#
# Debian's libtbb is not instrumented: TSan would see neither the work TBB hands its workers
# nor the wait for them, and report every parallel loop. So oneTBB is built here from Debian's
# own source package (the same version as libtbb-dev, with TBB_SANITIZE=thread) and put first
# on the library path, for Relief and for Embree alike. That needs a deb-src entry, added as
# /etc/apt/sources.list.d/relief-deb-src.sources when apt has none (as root). Suppressions for
# the other uninstrumented libraries, each with its reason: tests/sanitizers/tsan.supp.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
build="${TSAN_BUILD:-build-tsan}"
jobs="$(nproc)"
tbb="$build/onetbb"

if [ ! -f "$tbb/install/lib/libtbb.so.12" ]; then
  if ! grep -rqs '^Types:.*deb-src\|^deb-src' /etc/apt/sources.list /etc/apt/sources.list.d/; then
    if [ "$(id -u)" -ne 0 ]; then
      echo "relief tsan: apt has no deb-src entry for oneTBB's source; as root this script adds one" >&2
      exit 2
    fi
    cat >/etc/apt/sources.list.d/relief-deb-src.sources <<'SRC'
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
    apt-get update -q >/dev/null
  fi
  rm -rf "$tbb"
  mkdir -p "$tbb"
  (cd "$tbb" && apt-get source -q onetbb >/dev/null 2>&1)
  src=$(find "$tbb" -maxdepth 1 -type d -name 'onetbb-*' | head -1)
  cmake -S "$src" -B "$tbb/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_STRICT=OFF -DTBB_EXAMPLES=OFF \
    -DCMAKE_INSTALL_PREFIX="$root/$tbb/install" >/dev/null
  cmake --build "$tbb/build" -j "$jobs" >/dev/null
  cmake --install "$tbb/build" >/dev/null
fi

cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRELIEF_SANITIZE=thread \
  -DTBB_DIR="$root/$tbb/install/lib/cmake/TBB" >/dev/null
cmake --build "$build" -j "$jobs"
export LD_LIBRARY_PATH="$root/$tbb/install/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 history_size=7 suppressions=$root/tests/sanitizers/tsan.supp"
cd "$build"
ctest --output-on-failure -j "$jobs" -L render -E '^peers_' --timeout 1500
