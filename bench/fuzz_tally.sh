#!/usr/bin/env bash
# Executions per fuzz target from the long campaigns' log (bench/fuzz_long.sh appends one
# line per campaign to BUILD/fuzz/long-runs.log), counting only campaigns that ended clean:
# rc=0 (done) or rc=72 (interrupted), artifacts=0 (a timeout that did not reproduce is not a
# finding), from a time on: a fix of a reader starts its count again. A line holding
# `supersedes=TIME` replaces that target's line of that time (a correction written by hand,
# e.g. a timeout replayed after the fact).
#   bash bench/fuzz_tally.sh [BUILD=build-asan] [SINCE=1970-01-01T00:00:00Z] [TARGET=TIME ...]
# TARGET=TIME sets a later start for one target (e.g. fuzz_read_7scenes=2026-12-15T11:20:00Z
# after its reader changed). Prints a table and, below it, every campaign not counted.
set -euo pipefail
build=${1:-build-asan}
since=${2:-1970-01-01T00:00:00Z}
time_re='^[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z$'
if ! [[ $since =~ $time_re ]]; then echo "fuzz_tally.sh: SINCE '$since' is not a UTC time like 2026-12-15T11:20:00Z" >&2; exit 2; fi
shift $(( $# > 2 ? 2 : $# ))
for o in "$@"; do
  if ! [[ ${o#*=} =~ $time_re ]] || [[ $o != fuzz_*=* ]]; then echo "fuzz_tally.sh: '$o' is not TARGET=TIME" >&2; exit 2; fi
done
log="$build/fuzz/long-runs.log"
[ -f "$log" ] || { echo "fuzz_tally.sh: no $log (run bench/fuzz_long.sh first)" >&2; exit 2; }
awk -v since="$since" -v overrides="$*" '
  function field(name,   i) { for (i = 3; i <= NF; ++i) if (index($i, name "=") == 1) return substr($i, length(name) + 2); return "" }
  BEGIN { n = split(overrides, o, " "); for (i = 1; i <= n; ++i) { split(o[i], kv, "="); start[kv[1]] = kv[2] } }
  { line[NR] = $0; s = field("supersedes"); if (s != "") gone[$2 " " s] = 1 }
  END {
    for (k = 1; k <= NR; ++k) {
      $0 = line[k]; t = $2
      if (($2 " " $1) in gone) continue
      if ($1 < ((t in start) ? start[t] : since)) continue
      rc = field("rc"); ex = field("executions"); art = field("artifacts")
      if ((rc == "0" || rc == "72") && art == "0" && ex ~ /^[0-9]+$/) { clean[t] += ex; runs[t]++ }
      else skipped = skipped "  " $0 "\n"
    }
    printf "%-26s %14s %6s\n", "target", "clean execs", "runs"
    for (t in clean) printf "%-26s %14d %6d\n", t, clean[t], runs[t] | "sort"
    close("sort")
    if (skipped != "") printf "not counted (a finding, an error or no count):\n%s", skipped
  }' "$log"
