#!/usr/bin/env bash
# Executions per fuzz target from the long campaigns' log (bench/fuzz_long.sh appends one
# line per campaign to BUILD/fuzz/long-runs.log), counting only campaigns that ended without
# a finding (artifacts=0; timeouts that did not reproduce are not findings), from a time on:
# a fix of a reader starts its count again.
#   bash bench/fuzz_tally.sh [BUILD=build-asan] [SINCE=1970-01-01T00:00:00Z] [TARGET=TIME ...]
# TARGET=TIME sets a later start for one target (e.g. fuzz_read_7scenes=2026-12-15T11:20:00Z
# after its reader changed). Prints a table and, below it, every campaign that found something.
set -euo pipefail
build=${1:-build-asan}
since=${2:-1970-01-01T00:00:00Z}
shift $(( $# > 2 ? 2 : $# ))
log="$build/fuzz/long-runs.log"
[ -f "$log" ] || { echo "fuzz_tally.sh: no $log (run bench/fuzz_long.sh first)" >&2; exit 2; }
awk -v since="$since" -v overrides="$*" '
  BEGIN { n = split(overrides, o, " "); for (i = 1; i <= n; ++i) { split(o[i], kv, "="); start[kv[1]] = kv[2] } }
  {
    t = $2; ts = $1; from = (t in start) ? start[t] : since
    if (ts < from) next
    ex = 0; art = 0
    for (i = 3; i <= NF; ++i) {
      if ($i ~ /^executions=/) { ex = substr($i, 12) + 0 }
      if ($i ~ /^artifacts=/) { art = substr($i, 11) + 0 }
    }
    if (art > 0) { found[t] = found[t] "  " $0 "\n"; next }
    clean[t] += ex; runs[t]++
  }
  END {
    printf "%-26s %14s %6s\n", "target", "clean execs", "runs"
    for (t in clean) printf "%-26s %14d %6d\n", t, clean[t], runs[t] | "sort"
    close("sort")
    header = 0
    for (t in found) { if (!header++) print "with a finding (not counted):"; printf "%s", found[t] }
  }' "$log"
