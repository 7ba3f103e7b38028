#!/usr/bin/env bash
# Installs the pinned Khronos glTF validator into tools/gltf_validator/node_modules
# (npm ci: exactly the versions in package-lock.json). Needs node and npm.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if ! command -v npm >/dev/null 2>&1; then
  echo "gltf_validator: npm not found; install nodejs and npm first" >&2
  exit 1
fi
cd "$here"
npm ci --no-audit --no-fund --loglevel=error
echo "gltf_validator: installed gltf-validator $(node -p "require('gltf-validator/package.json').version")"
