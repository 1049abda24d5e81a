#!/usr/bin/env bash
# Fuzz the scene reader: scripts/fuzz.sh [SECONDS] [FUZZ_BINARY] [SCRATCH_DIR]
# Default: 600 seconds with build/tests/fuzz_scene. The kept corpus (tests/fuzz/corpus_scene) is only
# read; new interesting inputs go to the scratch directory. Fails on any crash, hang (>10 s per input),
# sanitizer report or leak; crashing inputs are written to the scratch directory.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-600}"
bin="${2:-$here/build/tests/fuzz_scene}"
scratch="${3:-$here/build/fuzz_scratch}"
mkdir -p "$scratch/corpus"
exec "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
  -artifact_prefix="$scratch/" -print_final_stats=1 "$scratch/corpus" "$here/tests/fuzz/corpus_scene"
