#!/usr/bin/env bash
# Set-up, configure and build: scripts/build.sh [BUILD_DIR] [extra cmake args...]
# Release by default; pass -DCMAKE_BUILD_TYPE=Sanitize for the address/UB sanitizer build.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
shift || true
"$here/scripts/setup.sh"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" "$@" >/dev/null
cmake --build "$build" -j"$(nproc)"
