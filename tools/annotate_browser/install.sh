#!/usr/bin/env bash
# Installs the pinned chrome-remote-interface into tools/annotate_browser/node_modules
# (npm ci: exactly the versions in package-lock.json). Needs node and npm.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if ! command -v npm >/dev/null 2>&1; then
  echo "annotate_browser: npm not found; install nodejs and npm first" >&2
  exit 1
fi
cd "$here"
npm ci --no-audit --no-fund --loglevel=error
echo "annotate_browser: installed chrome-remote-interface $(node -p "require('chrome-remote-interface/package.json').version")"
