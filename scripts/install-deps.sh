#!/usr/bin/env bash
# Installs the Debian 12 packages Relief needs to build, test and run, when any is missing.
# As root it uses apt-get; otherwise it names the missing packages and how to install them.
set -euo pipefail

packages=(
  cmake ninja-build g++ pkg-config
  libembree-dev libopenimageio-dev openimageio-tools libopenexr-dev libtinygltf-dev
  libglm-dev libtbb-dev libgtest-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev
  libfmt-dev python3 python3-numpy clang-format git chromium fonts-dejavu-core
  pybind11-dev python3-dev python3-pytest python3-openimageio python3-jsonschema
  slurmctld slurmd slurm-client munge
  blender embree-tools clang-14 libfuzzer-14-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# The test oracles run on Node.js with npm. Any installation will do (Debian's nodejs + npm,
# or NodeSource's nodejs, which bundles npm and conflicts with Debian's npm package), so the
# commands are checked, not the packages.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  missing+=(nodejs npm)
fi
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "relief: installing missing Debian packages: ${missing[*]}" >&2
if [ "$(id -u)" -ne 0 ]; then
  echo "relief: not root; run:  sudo apt-get install -y ${missing[*]}" >&2
  exit 2
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -q >/dev/null
apt-get install -y -q --no-install-recommends "${missing[@]}"
