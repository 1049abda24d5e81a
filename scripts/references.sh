#!/usr/bin/env bash
# Reference profiles for regression checks: short, fixed-seed runs of the default scenes by both engines.
#   scripts/references.sh check [GRANSHOCK]   fresh runs, each checked against validation/reference/ (ctest runs this)
#   scripts/references.sh regen [GRANSHOCK]   rewrite validation/reference/ (see README: when this is legitimate)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode="${1:?usage: references.sh check|regen [GRANSHOCK]}"
bin="${2:-$here/build/cli/granshock}"
source "$here/scripts/env.sh"
ref="$here/validation/reference"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
# Small on purpose: a few cycles, coarse bins and grids, so the check takes seconds.
common=(--set sampling.phases=10 --set sampling.bin_width=1.0 --set sampling.transient_cycles=2 --set sampling.cycles=3
        --set md.blocks=3 --set continuum.cells=100)
runs=(
  "md shock-frictionless md-frictionless.h5"
  "md shock-frictional md-frictional.h5"
  "continuum shock-frictionless continuum-frictionless.h5"
  "continuum shock-frictional continuum-frictional.h5"
)
status=0
for r in "${runs[@]}"; do
  read -r engine scene file <<<"$r"
  "$bin" "$engine" "$scene" "${common[@]}" --quiet -o "$out/$file" >/dev/null
  if [ "$mode" = regen ]; then
    mkdir -p "$ref"
    cp "$out/$file" "$ref/$file"
    echo "wrote $ref/$file"
  else
    echo "== $file"
    "$bin" check "$out/$file" "$ref/$file" --worst 3 || status=1
  fi
done
exit $status
