#!/usr/bin/env bash
# The whole test suite: set-up, build, ctest. Extra arguments go to ctest (e.g. -R scene).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$here/scripts/env.sh"
"$here/scripts/build.sh" "$here/build" >/dev/null
cd "$here/build"
exec ctest --output-on-failure -j"$(nproc)" "$@"
