#!/usr/bin/env bash
# Prints the Debian packages that hold the shared libraries the given executables load
# (ldd), one per line, for the Dockerfile's runtime stage: the image then carries these
# libraries, not the compilers and -dev packages the build stage needed.
#   bash docker/runtime_packages.sh /usr/local/bin/skelseg /usr/local/bin/skelsegd
# Exit code 1 (naming it) when a library belongs to no package: never a silent omission.
set -euo pipefail
owner() {  # the package of one library path; /lib and /usr/lib are the same folder (merged /usr)
  local p=$1 real candidates c
  real=$(realpath "$p")
  candidates=("$p" "$real" "${p#/usr}" "${real#/usr}" "/usr$p" "/usr$real")
  for c in "${candidates[@]}"; do
    if out=$(dpkg -S "$c" 2>/dev/null); then echo "${out%%:*}"; return 0; fi
  done
  echo "runtime_packages.sh: $p (needed by $2) belongs to no Debian package" >&2
  return 1
}
for exe in "$@"; do
  ldd "$exe" | awk -v exe="$exe" '/not found/ {print "runtime_packages.sh: " exe ": " $0 > "/dev/stderr"; bad = 1}
                                  /=>/ && $3 ~ /^\// {print $3} END {exit bad}' | while read -r lib; do owner "$lib" "$exe"; done
done | sed 's/:.*//' | sort -u
