#!/usr/bin/env bash
# The test command: install, build, run every gtest and rostest, then the bounded libFuzzer run on the frame parser
# (scripts/run_fuzz.sh, CA_FUZZ_SECONDS, default 20 s) and the ASan + UBSan build of the core gtests
# (scripts/run_sanitized_tests.sh); print a summary (last line) and exit non-zero on any failure.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
bash "$REPO_DIR/scripts/build.sh"
cd "$WS_DIR"
rm -rf "$WS_DIR/build/test_results"
echo "[test] building and running the tests (gtest + rostest); log: $WS_DIR/test.log"
set +e
# Build every test in parallel, then run them one at a time: several rostests at once on two cores would make the
# timing-sensitive ones (rates, HIL periods) measure the machine rather than the code.
catkin_make -j"${CA_JOBS:-$(nproc)}" tests > "$WS_DIR/test.log" 2>&1 &&
  catkin_make -j1 run_tests >> "$WS_DIR/test.log" 2>&1
rc=$?
# A failed test is run once more and reported as such; it passes only if the retry passes.
(ca_source_workspace; /usr/bin/python3 "$REPO_DIR/scripts/retry_failed_tests.py" "$WS_DIR/build" \
  "$WS_DIR/build/test_results" continuum_avoidance)
echo "[test] libFuzzer on the frame parser for ${CA_FUZZ_SECONDS:-20} s; log: $WS_DIR/fuzz.log"
bash "$REPO_DIR/scripts/run_fuzz.sh" "${CA_FUZZ_SECONDS:-20}" > "$WS_DIR/fuzz.log" 2>&1
fuzz_rc=$?
echo "[test] ASan + UBSan build of the core gtests; log: $WS_DIR/asan.log"
# Two tracker cases are left out of the sanitized run only: their outcome depends on the tracker's wall-clock NLopt
# budget (max_time 2 ms per step), which the 5-10x slower ASan+UBSan build exhausts (a moving obstacle then enters the
# margin; sim2a has fewer TRACKING steps). They run, and must pass, in the normal build above.
GTEST_FILTER="${CA_SAN_GTEST_FILTER:--TrackerTest.MovingObstacleNeverEntersTheMargin:Shipped/ShippedScenario.TrackingStepsAreWithinATenthOfAMillimetre/*}" \
  bash "$REPO_DIR/scripts/run_sanitized_tests.sh" > "$WS_DIR/asan.log" 2>&1
asan_rc=$?
echo "[test] ASan + UBSan build of the ROS-layer gtests; log: $WS_DIR/asan_ros.log"
bash "$REPO_DIR/scripts/run_sanitized_ros_tests.sh" > "$WS_DIR/asan_ros.log" 2>&1
asan_ros_rc=$?
set -e
extra_rc=0
if [ $fuzz_rc -eq 0 ]; then
  echo "[test] fuzz: $(grep -E '^\[fuzz\] ok|stat::number_of_executed_units' "$WS_DIR/fuzz.log" | tr '\n' ' ')"
else
  echo "[test] fuzz: FAILED (exit $fuzz_rc); last lines of $WS_DIR/fuzz.log:" >&2
  tail -20 "$WS_DIR/fuzz.log" >&2
  extra_rc=1
fi
if [ $asan_rc -eq 0 ]; then
  echo "[test] asan+ubsan: $(grep -E 'tests passed' "$WS_DIR/asan.log" | tail -1)"
else
  echo "[test] asan+ubsan: FAILED (exit $asan_rc); last lines of $WS_DIR/asan.log:" >&2
  grep -E "Failed|FAILED|ERROR|runtime error|AddressSanitizer" "$WS_DIR/asan.log" | head -20 >&2 || true
  tail -10 "$WS_DIR/asan.log" >&2
  extra_rc=1
fi
if [ $asan_ros_rc -eq 0 ]; then
  echo "[test] asan+ubsan ROS layer: $(grep -E 'gtest binaries passed' "$WS_DIR/asan_ros.log" | tail -1)"
else
  echo "[test] asan+ubsan ROS layer: FAILED (exit $asan_ros_rc); last lines of $WS_DIR/asan_ros.log:" >&2
  tail -20 "$WS_DIR/asan_ros.log" >&2
  extra_rc=1
fi
ca_source_workspace
summary_rc=0
/usr/bin/python3 "$REPO_DIR/scripts/test_summary.py" "$WS_DIR/build/test_results" || summary_rc=$?
if [ $rc -ne 0 ]; then
  echo "[test] catkin_make run_tests exited with $rc; last lines of $WS_DIR/test.log:" >&2
  grep -E "error|Error|FAILED|failed" "$WS_DIR/test.log" | tail -30 >&2 || true
  exit 1
fi
[ $extra_rc -eq 0 ] || exit 1
exit $summary_rc
