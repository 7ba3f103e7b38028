#!/usr/bin/env bash
# The README's main command: installs dependencies, builds, runs the pipeline on the
# bundled sample scan in data/sample/ and prints where the outputs are:
# out/<name>.glb, out/<name>.fbx, out/report.json, out/report.html (and the fused volume).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
build=${SKELSEG_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --parallel "$(nproc)" --target skelseg
out=${1:-out}
cache=${SKELSEG_CACHE:-cache}
mkdir -p "$cache"
"$build/skelseg" run --scan data/sample/scan --annotations data/sample/scan/annotations.json \
  --out "$out" --cache "$cache"
echo "outputs:"
for f in "$out"/*.glb "$out"/*.fbx "$out/report.json" "$out/report.html"; do
  echo "  $(realpath "$f")"
done
echo "open report.html in a browser to see the mesh by bone, the cuts and the test poses."
