#!/usr/bin/env bash
# Installs the Debian 12 packages Relief needs, when any is missing.
#   scripts/install-deps.sh build   what building and running Relief needs (make demo, make build)
#   scripts/install-deps.sh peers   build + the peer renderers (Blender Cycles, Embree's tutorials)
#   scripts/install-deps.sh         everything the test suite uses (make test): build, the test
#                                   libraries, the Python module's, the Slurm cluster, the
#                                   MikkTSpace oracle (Node.js), the fuzzers' compiler, the peers
# As root it uses apt-get; otherwise it names the missing packages and how to install them.
set -euo pipefail

group=${1:-test}
build=(
  cmake ninja-build g++ pkg-config
  libembree-dev libopenimageio-dev libopenexr-dev libtinygltf-dev libtinyobjloader-dev
  libglm-dev libtbb-dev libcli11-dev nlohmann-json3-dev libfmt-dev fonts-dejavu-core
  openimageio-tools  # OpenImageIO's CMake package names its tools (iconvert) and fails without
)
peers=(blender embree-tools python3 python3-numpy python3-openimageio)
test=(
  libgtest-dev libbenchmark-dev python3 python3-numpy clang-format git chromium
  pybind11-dev python3-dev python3-pytest python3-openimageio python3-jsonschema
  slurmctld slurmd slurm-client munge
  clang-14 libfuzzer-14-dev
)
case "$group" in
  build) packages=("${build[@]}") ;;
  peers) packages=("${build[@]}" "${peers[@]}") ;;
  test) packages=("${build[@]}" "${peers[@]}" "${test[@]}") ;;
  *) echo "install-deps.sh: unknown group '$group' (build, peers or test)" >&2; exit 2 ;;
esac

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# The test oracles run on Node.js with npm. Any installation will do (Debian's nodejs + npm,
# or NodeSource's nodejs, which bundles npm and conflicts with Debian's npm package), so the
# commands are checked, not the packages.
if [ "$group" = test ] && { ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; }; then
  missing+=(nodejs npm)
fi
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
# Duplicates between the groups are harmless to apt-get but noisy in the message.
mapfile -t missing < <(printf '%s\n' "${missing[@]}" | awk '!seen[$0]++')
echo "relief: installing missing Debian packages: ${missing[*]}" >&2
if [ "$(id -u)" -ne 0 ]; then
  echo "relief: not root; run:  sudo apt-get install -y ${missing[*]}" >&2
  exit 2
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -q >/dev/null
apt-get install -y -q --no-install-recommends "${missing[@]}"
