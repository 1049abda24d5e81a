#!/usr/bin/env bash
# A tiny sweep exported as a Snakemake workflow (granshock sweep --snakefile), run by `snakemake -j 2`, must
# give the table `granshock sweep` gives itself: same points, same numbers (the runs' wall times aside).
# Usage: tests/snakemake_sweep_test.sh GRANSHOCK_BINARY SOURCE_DIR. Exit 77 (ctest: skipped) only when
# snakemake is not installed; scripts/setup.sh installs it.
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: $0 GRANSHOCK_BINARY SOURCE_DIR" >&2
  exit 2
fi
bin="$1"
src="$2"
case "$bin" in /*) ;; *) bin="$PWD/$bin" ;; esac
if ! command -v snakemake >/dev/null 2>&1; then
  echo "snakemake is not installed (scripts/setup.sh installs it): skipped"
  exit 77
fi
# shellcheck source=/dev/null
source "$src/scripts/env.sh"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
scene="$src/examples/small-frictionless.toml"
sweep=(sweep "$scene" --vary drive.gamma=2.5,3 --engines md,continuum --replicas 2
       --set sampling.transient_cycles=2 --set sampling.cycles=2 --set md.blocks=2 --set continuum.cells=60)

"$bin" "${sweep[@]}" -o "$tmp/by-snakemake" --snakefile "$tmp/wf"
test -f "$tmp/wf/Snakefile"
if [ -e "$tmp/by-snakemake" ]; then
  echo "FAIL: the export ran or wrote something in the sweep directory" >&2
  exit 1
fi
grep -q "mpiexec -n 2" "$tmp/wf/Snakefile" || { echo "FAIL: the MD's replicas are not mpiexec ranks" >&2; exit 1; }
(cd "$tmp/wf" && snakemake -s Snakefile -j 2 --quiet >"$tmp/snakemake.log" 2>&1) || {
  cat "$tmp/snakemake.log" >&2
  echo "FAIL: snakemake failed" >&2
  exit 1
}
"$bin" "${sweep[@]}" -o "$tmp/direct" -j 2 -q >"$tmp/direct.log"

/usr/bin/python3 - "$tmp/by-snakemake/sweep.json" "$tmp/direct/sweep.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
def rows(t):
    return [{k: v for k, v in r.items() if not k.endswith("wall_seconds")} for r in t["rows"]]
assert a["columns"] == b["columns"], (a["columns"], b["columns"])
assert len(a["rows"]) == 2 and a["rows"][0].get("E_nu") is not None, a["rows"]
if rows(a) != rows(b):
    for ra, rb in zip(rows(a), rows(b)):
        for k in ra:
            if ra[k] != rb.get(k):
                print(f"{ra['label']} {k}: snakemake {ra[k]} direct {rb.get(k)}", file=sys.stderr)
    sys.exit("FAIL: the Snakemake workflow's table differs from granshock sweep's")
print(f"the Snakemake workflow's table equals granshock sweep's: {len(a['rows'])} points, {len(a['columns'])} columns")
PY
test -f "$tmp/by-snakemake/report/index.html"
