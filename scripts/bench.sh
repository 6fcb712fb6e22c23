#!/usr/bin/env bash
# Builds, then runs every Google Benchmark binary of bench/ (pass a filter regex as $1, e.g. 'Tip').
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
bash "$REPO_DIR/scripts/build.sh"
for b in "$WS_DIR"/devel/lib/continuum_avoidance/bench_*; do
  echo "== $(basename "$b")"
  "$b" --benchmark_filter="${1:-.}" --benchmark_min_time=0.3
done
