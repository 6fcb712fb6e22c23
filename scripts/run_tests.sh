#!/usr/bin/env bash
# The test command: install, build, run every gtest and rostest, print a summary, exit non-zero on any failure.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
bash "$REPO_DIR/scripts/build.sh"
cd "$WS_DIR"
rm -rf "$WS_DIR/build/test_results"
echo "[test] building and running the tests (gtest + rostest); log: $WS_DIR/test.log"
set +e
catkin_make -j"${CA_JOBS:-$(nproc)}" run_tests > "$WS_DIR/test.log" 2>&1
rc=$?
set -e
ca_source_workspace
summary_rc=0
/usr/bin/python3 "$REPO_DIR/scripts/test_summary.py" "$WS_DIR/build/test_results" || summary_rc=$?
if [ $rc -ne 0 ]; then
  echo "[test] catkin_make run_tests exited with $rc; last lines of $WS_DIR/test.log:" >&2
  grep -E "error|Error|FAILED|failed" "$WS_DIR/test.log" | tail -30 >&2 || true
  exit 1
fi
exit $summary_rc
