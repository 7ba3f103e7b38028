#!/usr/bin/env bash
# The README's main command: installs dependencies, builds, runs the pipeline on the
# bundled sample scan in data/sample/ and prints where the outputs are.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
build=${SKELSEG_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --parallel "$(nproc)" --target skelseg
out=${1:-out/sample}
cache=${SKELSEG_CACHE:-cache}
mkdir -p "$cache"
"$build/skelseg" run --scan data/sample/scan --annotations data/sample/scan/annotations.json \
  --out "$out" --cache "$cache"
echo "outputs in $out:"
ls -l "$out"
echo "not produced yet: the separated mesh, the rig (.glb, .fbx) and report.html;"
echo "the pipeline ends at the voxel segmentation today (see README.md, 'Status')."
