#!/usr/bin/env bash
# Usage: bash scripts/check_skips.sh KIND BUILD_DIR
# After a ctest run in BUILD_DIR whose output was saved as BUILD_DIR/ctest-output.txt:
# lists every test CTest reports "(Skipped)" with its reason (the GoogleTest skip message,
# or a script's last line, from running the test again alone).
# KIND names the build (release, asan, tsan). When CI=true, a skip that is not allowed for
# KIND in tests/allowed_skips.txt (or the file SKELSEG_ALLOWED_SKIPS names) fails the run,
# exit 1, naming the test and its reason: a Blender, Chromium, Slurm or validator test that
# cannot start must not leave CI green with its coverage gone (issue 26 item 8). Elsewhere
# a skip stays a skip (exit 0).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
kind=${1:?usage: check_skips.sh KIND BUILD_DIR}
build=${2:?usage: check_skips.sh KIND BUILD_DIR}
allowed_file=${SKELSEG_ALLOWED_SKIPS:-$root/tests/allowed_skips.txt}
output="$build/ctest-output.txt"
for f in "$output" "$allowed_file"; do
  if [ ! -f "$f" ]; then
    echo "check_skips: $f is missing" >&2
    exit 2
  fi
done

# The reason a test gave, from running it again alone (a skip is quick; ctest's own
# LastTest.log is rewritten by any later ctest call in the folder, some tests make one):
# the line after GoogleTest's "file:line: Skipped", else the test's last line of output.
reason_of() {
  local pattern
  pattern=$(printf '%s' "$1" | sed 's/[][\\.^$*+?(){}|/]/\\&/g')
  (cd "$build" && ctest -R "^${pattern}\$" -V 2>&1) | awk '
    /^[0-9]+: / { sub(/^[0-9]+: /, ""); if (skipped_next) { reason = $0; skipped_next = 0; found = 1 }
                  else if (/: Skipped$/) skipped_next = 1
                  else if (NF && !/^(Test command|Working Directory|Test timeout computed|Environment variables)/) last = $0
                  next }
    END { print (found ? reason : last) }'
}

mapfile -t skipped < <(sed -n 's/^[[:space:]]*[0-9]* - \(.*\) (Skipped)$/\1/p' "$output")
bad=0
for name in "${skipped[@]}"; do
  [ -n "$name" ] || continue
  why=$(reason_of "$name")
  # allowed_skips.txt: "KIND TEST reason", KIND one build's name or "*"; # starts a comment.
  if awk -v kind="$kind" -v name="$name" '
      /^[[:space:]]*(#|$)/ { next }
      ($1 == kind || $1 == "*") && $2 == name { found = 1 }
      END { exit found ? 0 : 1 }' "$allowed_file"; then
    echo "skipped ($kind, allowed): $name: $why"
  elif [ "${CI:-}" = "true" ]; then
    echo "SKIP NOT ALLOWED IN CI ($kind): $name: $why" >&2
    bad=1
  else
    echo "skipped ($kind; would fail with CI=true): $name: $why"
  fi
done
if [ "$bad" -ne 0 ]; then
  echo "check_skips: coverage lost in $kind: the tests above could not run (allow one on purpose in ${allowed_file#"$root"/})" >&2
  exit 1
fi
