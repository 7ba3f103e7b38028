#!/usr/bin/env bash
# Fuzzes one target for a fixed time from its seeds, regressions and the build's corpus:
#   run_target.sh BINARY FUZZ_SOURCE_DIR FUZZ_BUILD_DIR [extra libFuzzer flags]
# SKELSEG_FUZZ_SECONDS (default 20): -max_total_time. Limits: 2 GB RSS, 1 GB per malloc,
# 10 s per input: exceeding any is a finding. Crash inputs go to FUZZ_BUILD_DIR/artifacts/.
# Scratch files go to SKELSEG_FUZZ_TMPDIR (default /dev/shm when writable, else $TMPDIR).
# Exit code: libFuzzer's (0 = no finding).
set -euo pipefail
binary=$1 src=$2 out=$3
shift 3
name=$(basename "$binary")
corpus="$out/corpus/$name"
mkdir -p "$corpus" "$out/artifacts/$name"
dirs=("$corpus")
for d in "$src/seeds/$name" "$src/regressions/$name" "$out/generated/$name"; do
  if [ -d "$d" ]; then dirs+=("$d"); fi
done
# Every execution writes its input to a scratch file: on a tmpfs that is a memory copy, on a
# disk it is block I/O (2.7x fewer executions per second here). SKELSEG_FUZZ_TMPDIR overrides.
scratch=${SKELSEG_FUZZ_TMPDIR:-/dev/shm}
if [ -d "$scratch" ] && [ -w "$scratch" ]; then export TMPDIR=$scratch; fi
dict=()
if [ -f "$src/dictionaries/$name.dict" ]; then dict=("-dict=$src/dictionaries/$name.dict"); fi
exec "$binary" -max_total_time="${SKELSEG_FUZZ_SECONDS:-20}" -rss_limit_mb=2048 -malloc_limit_mb=1024 \
  -timeout=10 -print_final_stats=1 -artifact_prefix="$out/artifacts/$name/" "${dict[@]}" "$@" "${dirs[@]}"
