#!/usr/bin/env bash
# The sanitizer part of CI (called by scripts/test.sh; runnable alone):
#   build-asan: clang-14 -O1, AddressSanitizer + UndefinedBehaviorSanitizer + libFuzzer
#     coverage (SKELSEG_FUZZ=ON): the whole test suite, then every fuzz target for
#     SKELSEG_FUZZ_SECONDS (default 20) each, from committed seeds and fuzz/make_corpora.sh's.
#   build-tsan: clang-14 -O1, ThreadSanitizer: the tests of the parallel parts (fusion, the
#     cleanup passes, per-bone fast marching, segmentation, skinning and the harmonic
#     weights, the DAG runner, concurrent runs sharing a cache, the daemon, the annotate
#     server's HTTP, live-run and thumbnail threads) with a ThreadSanitizer-instrumented libtbb
#     (scripts/build_tsan_tbb.sh), so TBB's worker threads are checked too.
# Any sanitizer report aborts its process (-fno-sanitize-recover=all, halt_on_error), so the
# test fails and so does this script. Tests honour SKELSEG_SANITIZER_BUILD (compiled in) to
# shrink their biggest cases. Timings: bench/README.md, "Fuzzing and sanitizers".
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
stamp() { echo "== sanitizers $(date -u +%H:%M:%S): $*"; }
# `time` after each build and test step: wall, and the CPU time a quiet machine would need.
launcher=()
if command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="$root"
  # The sanitizer builds carry debug info (-g1), for which ccache would also hash the build
  # directory's absolute path: clean clones at other paths would never hit the cache.
  export CCACHE_NOHASHDIR=true
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
jobs=$(nproc)
common=(-G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-14 -DSKELSEG_BUILD_BENCH=OFF "${launcher[@]}")
source scripts/sanitizer_env.sh

asan=${SKELSEG_ASAN_BUILD_DIR:-build-asan}
stamp "build $asan"
cmake -S . -B "$asan" "${common[@]}" -DSKELSEG_FUZZ=ON >/dev/null
time cmake --build "$asan" --parallel "$jobs"
bash fuzz/make_corpora.sh "$asan"
stamp "test $asan"
time (cd "$asan" && ctest --output-on-failure --timeout 1800 -j "$jobs") 2>&1 | tee "$asan/ctest-output.txt"
bash scripts/check_skips.sh asan "$asan"

# ThreadSanitizer: the executables of the parallel parts and the binaries they run.
tsan=${SKELSEG_TSAN_BUILD_DIR:-build-tsan}
tsan_tests=(test_integrate_frame test_fuse_truth test_tsdf_vdb test_clean_volume test_fast_marching
  test_segment_truth test_skin_weights test_harmonic_bone_weights test_pipeline_runner test_pipeline_cache
  test_skelsegd test_annotate_server test_sanitizers_report)
stamp "instrumented libtbb"
pin=()
tsan_tbb=(-DSKELSEG_TSAN_TBB_DIR=)
if tbb_lib=$(bash scripts/build_tsan_tbb.sh); then
  tsan_tbb=(-DSKELSEG_TSAN_TBB_DIR="$tbb_lib")
else
  # Without an instrumented libtbb TSan reports false races in every parallel_for. Pinned to
  # one CPU TBB starts no worker threads: TSan then checks our own threads only (the DAG
  # runner, the daemon, concurrent runners); races inside TBB-parallel loops go unchecked.
  echo "WARNING: no instrumented libtbb: the TSan tests run on one CPU and do NOT check the" \
    "TBB-parallel loops (fusion, fast marching, ...)" >&2
  pin=(taskset -c 0)
fi
stamp "build $tsan"
cmake -S . -B "$tsan" "${common[@]}" -DSKELSEG_SANITIZE=thread "${tsan_tbb[@]}" >/dev/null
time cmake --build "$tsan" --parallel "$jobs" --target skelseg skelsegd "${tsan_tests[@]}"
if [ ${#pin[@]} -eq 0 ]; then
  # The instrumented library must be the one every test process loads (by rpath).
  # (ldd's output is taken whole first: grep -q stops reading early, and with pipefail the
  # SIGPIPE'd ldd would fail the check.)
  loaded=$(ldd "$tsan/skelseg")
  if ! grep -qF "libtbb.so.12 => $tbb_lib/" <<<"$loaded"; then
    echo "test_sanitizers: $tsan/skelseg does not load $tbb_lib/libtbb.so.12" >&2
    exit 1
  fi
fi
stamp "test $tsan"
# Only the built executables' tests (the others are listed as <name>_NOT_BUILT).
time (cd "$tsan" && "${pin[@]}" ctest --output-on-failure --timeout 1800 -j "$jobs" -E '_NOT_BUILT$') 2>&1 |
  tee "$tsan/ctest-output.txt"
bash scripts/check_skips.sh tsan "$tsan"
stamp "done"
