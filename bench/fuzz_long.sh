#!/usr/bin/env bash
# Long fuzzing campaigns: every fuzz target (or those named) for -runs=N executions each
# (default 10,000,000, issue 9's target), one after another at nice 19, from the committed
# seeds, fuzz/make_corpora.sh's corpora and each target's growing corpus in BUILD/fuzz/.
#   bash bench/fuzz_long.sh [target ...]
# Env: SKELSEG_FUZZ_BUILD_DIR (default build-asan: configured with SKELSEG_FUZZ=ON, as
# scripts/test_sanitizers.sh does), SKELSEG_FUZZ_RUNS (default 10000000),
# SKELSEG_FUZZ_MAX_SECONDS (default 0 = no time limit; else -max_total_time per target),
# SKELSEG_FUZZ_JOBS (default 1: targets fuzzed at the same time, one process each),
# SKELSEG_FUZZ_TIMEOUT (default 60: seconds per input; wall-clock, and a campaign at nice 19
# beside a build can be starved for more than CI's 10 s: session 7 saw a false 14 s timeout).
# A timeout input is replayed at nice 0 with CI's 10 s limit: one that passes there is moved
# to artifacts/TARGET/not-reproduced/ and not counted (the line says `unreproduced=N`).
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
timeout=${SKELSEG_FUZZ_TIMEOUT:-60}
campaign() {
  local t=$1 log="$build/fuzz/long-$1.log" dir="$build/fuzz/artifacts/$1" start rc secs execs crashes line
  local before before_count unreproduced=0 a
  mkdir -p "$dir"
  before=$(ls "$dir")
  before_count=$(ls "$dir" | grep -vx not-reproduced | wc -l)
  start=$(date +%s)
  SKELSEG_FUZZ_SECONDS=$max_seconds nice -n 19 bash fuzz/run_target.sh "$build/fuzz/$t" fuzz "$build/fuzz" \
    -runs="$runs" -timeout="$timeout" >"$log" 2>&1
  rc=$?
  secs=$(( $(date +%s) - start ))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  # Only this run's findings: earlier runs' crash inputs stay in the folder.
  for a in $(ls "$dir"); do
    if grep -qxF "$a" <<<"$before"; then continue; fi
    if [[ $a == timeout-* ]] && "$build/fuzz/$t" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 "$dir/$a" \
      >>"$log.replay" 2>&1; then
      mkdir -p "$dir/not-reproduced"
      mv "$dir/$a" "$dir/not-reproduced/"
      unreproduced=$((unreproduced + 1))
    fi
  done
  crashes=$(( $(ls "$dir" | grep -vx not-reproduced | wc -l) - before_count ))
  if [ "$crashes" -eq 0 ] && [ "$unreproduced" -gt 0 ]; then rc=0; fi
  line="$(date -u +%FT%TZ) $t rc=$rc executions=${execs:-?} seconds=$secs artifacts=$crashes unreproduced=$unreproduced"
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
