#!/usr/bin/env bash
# Installs the pinned three.js into tools/threejs_load/node_modules (npm ci: exactly the
# versions in package-lock.json). Needs node and npm.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if ! command -v npm >/dev/null 2>&1; then
  echo "threejs_load: npm not found; install nodejs and npm first" >&2
  exit 1
fi
cd "$here"
npm ci --no-audit --no-fund --loglevel=error
echo "threejs_load: installed three $(node -p "require('three/package.json').version")"
