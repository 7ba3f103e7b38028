#!/usr/bin/env bash
# The README's test command: installs dependencies, builds with warnings as errors,
# runs the whole GoogleTest suite through CTest. Exit code: CTest's.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
build=${SKELSEG_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSKELSEG_WERROR=ON >/dev/null
cmake --build "$build" --parallel "$(nproc)"
cd "$build"
ctest --output-on-failure --timeout 900 -j "$(nproc)"
