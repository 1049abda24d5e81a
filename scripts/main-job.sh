#!/usr/bin/env bash
# The main job: set-up, build, then `granshock run` on the embedded default scenes. Extra arguments go
# to `granshock run` (e.g. --quick).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$here/scripts/env.sh"
"$here/scripts/build.sh" "$here/build" >/dev/null
exec "$here/build/cli/granshock" run "$@"
