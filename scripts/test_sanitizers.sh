#!/usr/bin/env bash
# The sanitizer part of CI (called by scripts/test.sh; runnable alone):
#   build-asan: clang-14, AddressSanitizer + UndefinedBehaviorSanitizer + libFuzzer coverage
#     (SKELSEG_FUZZ=ON): the whole test suite, then every fuzz target for
#     SKELSEG_FUZZ_SECONDS (default 20) each, from committed seeds and fuzz/make_corpora.sh's.
#   build-tsan: clang-14, ThreadSanitizer: the tests of the concurrent parts (the DAG
#     runner, concurrent runs sharing a cache, the daemon); see the note below about TBB.
# Any sanitizer report aborts its process (-fno-sanitize-recover=all, halt_on_error), so
# the test fails. Tests honour SKELSEG_SANITIZER_BUILD (compiled in) to shrink big cases.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
launcher=()
if command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="$root"
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
jobs=$(nproc)
common=(-G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-14 -DSKELSEG_BUILD_BENCH=OFF "${launcher[@]}")
supp="$root/tests/sanitizers"
# detect_leaks=0: OpenNI2 drivers leak ~9 KB at exit from modules they dlclose, whose stacks
# LSan cannot name (so no suppression can match them); the capture tests would all fail.
export ASAN_OPTIONS="detect_leaks=0:halt_on_error=1:detect_stack_use_after_return=0:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$supp/ubsan.supp"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp"

asan=${SKELSEG_ASAN_BUILD_DIR:-build-asan}
cmake -S . -B "$asan" "${common[@]}" -DSKELSEG_FUZZ=ON >/dev/null
cmake --build "$asan" --parallel "$jobs"
bash fuzz/make_corpora.sh "$asan"
(cd "$asan" && ctest --output-on-failure --timeout 1800 -j "$jobs")

# ThreadSanitizer: the executables of the concurrent parts (the DAG runner, concurrent runners
# sharing a cache, the daemon's worker threads) and the binaries they run. Debian's libtbb is
# not instrumented: TSan cannot see its hand-offs between threads and reports false races in
# every parallel_for (tests/sanitizers/tsan.supp says more). So the tests run pinned to one
# CPU (taskset), where TBB starts no worker threads and runs each parallel algorithm on the
# calling thread, and TSan checks everything between our own threads (std::thread, the
# daemon's workers and HTTP listener, concurrent runner processes and threads). Races inside
# TBB-parallel loops (fusion, per-bone fast marching) need an instrumented TBB: not checked.
tsan=${SKELSEG_TSAN_BUILD_DIR:-build-tsan}
tsan_tests=(test_pipeline_runner test_pipeline_cache test_skelsegd)
cmake -S . -B "$tsan" "${common[@]}" -DSKELSEG_SANITIZE=thread >/dev/null
cmake --build "$tsan" --parallel "$jobs" --target skelseg skelsegd "${tsan_tests[@]}"
# Only the built executables' tests (the others are listed as <name>_NOT_BUILT).
(cd "$tsan" && taskset -c 0 ctest --output-on-failure --timeout 1800 -j "$jobs" -E '_NOT_BUILT$')
