#!/usr/bin/env bash
# Long fuzzing campaigns: every fuzz target (or those named) for -runs=N executions each
# (default 10,000,000, issue 9's target), one after another at nice 19, from the committed
# seeds, fuzz/make_corpora.sh's corpora and each target's growing corpus in BUILD/fuzz/.
#   bash bench/fuzz_long.sh [target ...]
# Env: SKELSEG_FUZZ_BUILD_DIR (default build-asan: configured with SKELSEG_FUZZ=ON, as
# scripts/test_sanitizers.sh does), SKELSEG_FUZZ_RUNS (default 10000000),
# SKELSEG_FUZZ_MAX_SECONDS (default 0 = no time limit; else -max_total_time per target),
# SKELSEG_FUZZ_JOBS (default 1: targets fuzzed at the same time, one process each).
# Prints one line per target: executions done, seconds, crashes (artifacts written), and
# appends them to BUILD/fuzz/long-runs.log. Exit code: 1 if any target found something.
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/sanitizer_env.sh
build=${SKELSEG_FUZZ_BUILD_DIR:-build-asan}
runs=${SKELSEG_FUZZ_RUNS:-10000000}
max_seconds=${SKELSEG_FUZZ_MAX_SECONDS:-0}
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in fuzz/fuzz_*.cpp; do
    n=$(basename "$f" .cpp)
    case $n in fuzz_support|fuzz_images) ;; *) targets+=("$n") ;; esac
  done
fi
if [ ! -d "$build/fuzz/generated" ]; then bash fuzz/make_corpora.sh "$build"; fi
jobs=${SKELSEG_FUZZ_JOBS:-1}
campaign() {
  local t=$1 log="$build/fuzz/long-$1.log" start rc secs execs crashes line
  local before
  before=$(ls "$build/fuzz/artifacts/$t" 2>/dev/null | wc -l)
  start=$(date +%s)
  SKELSEG_FUZZ_SECONDS=$max_seconds nice -n 19 bash fuzz/run_target.sh "$build/fuzz/$t" fuzz "$build/fuzz" \
    -runs="$runs" >"$log" 2>&1
  rc=$?
  secs=$(( $(date +%s) - start ))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  # Only this run's findings: earlier runs' crash inputs stay in the folder.
  crashes=$(( $(ls "$build/fuzz/artifacts/$t" 2>/dev/null | wc -l) - before ))
  line="$(date -u +%FT%TZ) $t rc=$rc executions=${execs:-?} seconds=$secs artifacts=$crashes"
  echo "$line" | tee -a "$build/fuzz/long-runs.log"
  return $rc
}
status=0
running=0
for t in "${targets[@]}"; do
  if [ "$running" -ge "$jobs" ]; then
    wait -n || status=1
    running=$((running - 1))
  fi
  campaign "$t" &
  running=$((running + 1))
done
while [ "$running" -gt 0 ]; do
  wait -n || status=1
  running=$((running - 1))
done
exit $status
