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
  libmeshoptimizer-dev  # the triangle budget (src/skelseg/mesh/simplify_mesh.cpp)
  libopenni2-dev libopencv-contrib-dev
  libpng-dev libjpeg62-turbo-dev zlib1g-dev  # our PNG/JPEG codec (src/skelseg/io/decode_*.cpp)
  libjemalloc-dev  # the executables' allocator, with transparent huge pages (src/apps/malloc_conf.cpp)
  clang-14 libclang-rt-14-dev  # sanitizer and libFuzzer builds (scripts/test_sanitizers.sh)
  ccache  # only accelerates rebuilds; clean clones on one machine share its cache (scripts/test.sh)
)
# Tools the tests and benchmarks use as judges or peers.
# blender imports the .fbx/.glb (scripts/blender_check_rig.py), chromium opens report.html,
# nodejs runs the pinned Khronos glTF validator (tools/gltf_validator).
# slurm-wlm (slurmctld, slurmd, slurm-client) and munge: tests/test_farm_slurm.cpp starts
# a one-node Slurm of its own (its own config, state and munge socket; no system service).
tool_packages=(
  libopenvdb-tools python3-open3d python3-scikit-fmm python3-numpy
  blender chromium nodejs
  slurm-wlm slurm-client munge
)

want=("${build_packages[@]}")
if [ "${SKELSEG_NO_TOOLS:-0}" != "1" ]; then want+=("${tool_packages[@]}"); fi

missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
# npm is its own Debian package, but a nodejs from elsewhere may bring its own npm.
if [ "${SKELSEG_NO_TOOLS:-0}" != "1" ] && ! command -v npm >/dev/null 2>&1; then missing+=(npm); fi
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#want[@]} packages present"
else
  echo "install_deps: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The npm tools the tests run, each pinned by its tools/DIR/package-lock.json and installed
# by its tools/DIR/install.sh when the installed version differs: the glTF validator, three.js
# (whose GLTFLoader the tests load the .glb files with) and chrome-remote-interface (with
# which the annotate page's browser test drives chromium).
if [ "${SKELSEG_NO_TOOLS:-0}" != "1" ]; then
  tools_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tools"
  for tool in gltf_validator:gltf-validator threejs_load:three annotate_browser:chrome-remote-interface; do
    dir="$tools_dir/${tool%%:*}" package="${tool#*:}"
    want="$(node -p "require('$dir/package-lock.json').packages['node_modules/$package'].version")"
    have="$(node -p "try { require('$dir/node_modules/$package/package.json').version } catch (e) { '' }")"
    if [ "$have" = "$want" ]; then
      echo "install_deps: $package $have present"
    else
      "$dir/install.sh"
    fi
  done
fi
