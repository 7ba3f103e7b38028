#!/usr/bin/env bash
# Installs everything skelseg needs to build, test and benchmark, from Debian 12's
# packages only. Idempotent; run as root (or with sudo available) on a fresh machine.
# Used verbatim by the README's two commands, .ci/run and docker/Dockerfile.
set -euo pipefail

build_packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libeigen3-dev libopencv-dev libopenvdb-dev libtbb-dev nlohmann-json3-dev
  libspdlog-dev libfmt-dev libgtest-dev libgmock-dev libcli11-dev libxxhash-dev
  libtinygltf-dev libboost-iostreams-dev
)
# Tools the tests and benchmarks use as judges or peers.
tool_packages=(
  libopenvdb-tools python3-open3d python3-scikit-fmm python3-numpy
)

want=("${build_packages[@]}")
if [ "${SKELSEG_NO_TOOLS:-0}" != "1" ]; then want+=("${tool_packages[@]}"); fi

missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#want[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install_deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
