#!/usr/bin/env bash
# The README's test command: installs dependencies, builds with warnings as errors,
# runs the whole GoogleTest suite through CTest, then the sanitizer builds
# (scripts/test_sanitizers.sh: the whole suite and every fuzz target under ASan+UBSan, the
# parallel parts under TSan). SKELSEG_SANITIZERS=0 skips the sanitizer stage (a quick local
# run; CI never sets it); SKELSEG_TEST_DOCKER=1 adds the container image's test.
# With CI=true (.ci/run sets it) a test that skips without being allowed to in
# tests/allowed_skips.txt fails the run (scripts/check_skips.sh).
# Exit code: non-zero on any failure.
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
(cd "$build" && ctest --output-on-failure --timeout 900 -j "$(nproc)") 2>&1 | tee "$build/ctest-output.txt"
# Every skip with its reason; with CI=true one not in tests/allowed_skips.txt fails the run.
bash scripts/check_skips.sh release "$build"
echo "== release suite done $(date -u +%H:%M:%S)"
# CI's times for this stage (about 19 minutes with a warm ccache, 45-50 cold):
# bench/README.md, "The sanitizer stage of CI".
if [ "${SKELSEG_SANITIZERS:-1}" != "0" ]; then bash scripts/test_sanitizers.sh; fi
# The container image (docker/test_image.sh: a real image build, 10-15 minutes) only when
# asked: SKELSEG_TEST_DOCKER=1. Its exit code 77 means skipped, and says why.
if [ "${SKELSEG_TEST_DOCKER:-0}" = "1" ]; then
  rc=0
  SKELSEG_HOST_BINARY="${SKELSEG_HOST_BINARY:-$PWD/$build/skelseg}" bash docker/test_image.sh || rc=$?
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then exit "$rc"; fi
fi
