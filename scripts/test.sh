#!/usr/bin/env bash
# The README's test command: installs dependencies, builds with warnings as errors,
# runs the whole GoogleTest suite through CTest; with SKELSEG_SANITIZERS=1 also the
# sanitizer builds (scripts/test_sanitizers.sh: the whole suite under ASan+UBSan, the
# parallel parts under TSan). Exit code: non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
# ccache only accelerates (CCACHE_BASEDIR: clean clones at other paths hit the same cache).
launcher=()
if command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="$PWD"
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
build=${SKELSEG_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSKELSEG_WERROR=ON "${launcher[@]}" >/dev/null
cmake --build "$build" --parallel "$(nproc)"
(cd "$build" && ctest --output-on-failure --timeout 900 -j "$(nproc)")
echo "== release suite done $(date -u +%H:%M:%S)"
# The sanitizer stage is not yet on by default: no complete run of it (cold, about an hour
# of builds on the shared 2-core machine) has yet been timed against CI's 90 minutes; see
# bench/README.md, "The sanitizer stage of CI". SKELSEG_SANITIZERS=1 runs it.
if [ "${SKELSEG_SANITIZERS:-0}" = "1" ]; then bash scripts/test_sanitizers.sh; fi
