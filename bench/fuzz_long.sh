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
# A timeout or slow input is replayed at nice 0 with CI's 10 s limit: one that passes there is
# moved to artifacts/TARGET/not-reproduced/ and not counted (the line says `unreproduced=N`).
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
  local t=$1 log="$build/fuzz/long-$1.log" dir="$build/fuzz/artifacts/$1" stamp start rc secs execs line a
  local crashes=0 unreproduced=0
  mkdir -p "$dir"
  stamp=$(mktemp "$build/fuzz/.stamp-$t.XXXXXX")
  start=$(date +%s)
  # -report_slow_units: libFuzzer saves an input slower than this as slow-unit-* (10 s by
  # default); at nice 19 that too can be starvation, so it is replayed like a timeout.
  SKELSEG_FUZZ_SECONDS=$max_seconds nice -n 19 bash fuzz/run_target.sh "$build/fuzz/$t" fuzz "$build/fuzz" \
    -runs="$runs" -timeout="$timeout" -report_slow_units="$timeout" >"$log" 2>&1
  rc=$?
  secs=$(( $(date +%s) - start ))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  # This run's findings: the files written since it started (names are content hashes, so
  # a finding already in the folder is rewritten, not added).
  while IFS= read -r a; do
    case $(basename "$a") in
      timeout-* | slow-unit-*)
        if "$build/fuzz/$t" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 "$a" >>"$log.replay" 2>&1; then
          mkdir -p "$dir/not-reproduced"
          mv -f "$a" "$dir/not-reproduced/"
          unreproduced=$((unreproduced + 1))
          continue
        fi
        ;;
    esac
    crashes=$((crashes + 1))
  done < <(find "$dir" -maxdepth 1 -type f -newer "$stamp")
  rm -f "$stamp"
  # Exit codes: 0 done, 72 interrupted (SIGINT/SIGTERM), 70 timeout, else a crash or a limit.
  if [ "$crashes" -eq 0 ] && [ "$unreproduced" -gt 0 ] && [ "$rc" -eq 70 ]; then rc=0; fi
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
