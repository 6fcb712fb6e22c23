#!/usr/bin/env bash
# Builds the ROS-layer gtests (test/ros/: conversions, markers, parameters, URDF) in a separate catkin workspace with
# AddressSanitizer + UndefinedBehaviorSanitizer (-DCA_SANITIZE=ON) and runs them. The core gtests are sanitized by
# scripts/run_sanitized_tests.sh (a core-only CMake build); together they cover every gtest of the package.
# roscpp and the other ROS libraries come from Debian and are not instrumented: ASan checks our code and what it
# hands them; leak detection stays on.
# Exits non-zero on a build failure, a failing test or a sanitizer report.
#   scripts/run_sanitized_ros_tests.sh   (env CA_SAN_ROS_WS overrides the workspace, CA_JOBS the parallelism)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
WS="${CA_SAN_ROS_WS:-/tmp/ca_asan_ros_$(id -u)_$(basename "$REPO_DIR")_$(printf %s "$REPO_DIR" | md5sum | cut -c1-8)}"
JOBS="${CA_JOBS:-2}"
mkdir -p "$WS/src"
[ -e "$WS/src/continuum_avoidance" ] || ln -s "$REPO_DIR" "$WS/src/continuum_avoidance"
cd "$WS"
TESTS=()
for f in "$REPO_DIR"/test/ros/test_*.cpp; do TESTS+=("ros_$(basename "$f" .cpp)"); done
echo "[asan-ros] catkin_make ${TESTS[*]} in $WS (-j$JOBS)"
if ! catkin_make -j"$JOBS" -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCA_SANITIZE=ON \
     -DCA_BENCHMARKS=OFF -DCATKIN_ENABLE_TESTING=ON "${TESTS[@]}" > "$WS/build.log" 2>&1; then
  grep -E "error|Error" "$WS/build.log" | head -30 >&2 || true
  echo "[asan-ros] build FAILED: $WS/build.log" >&2
  exit 1
fi
set +u
# shellcheck disable=SC1091
source "$WS/devel/setup.bash"
set -u
export PATH="/usr/bin:/bin:$PATH"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
fail=0
passed=0
cd "$REPO_DIR"  # the tests' working directory (as catkin_add_gtest's WORKING_DIRECTORY)
for t in "${TESTS[@]}"; do
  bin="$WS/devel/lib/continuum_avoidance/$t"
  if "$bin" > "$WS/$t.log" 2>&1; then
    passed=$((passed + 1))
    echo "[asan-ros] $t: $(grep -E '^\[  PASSED  \]' "$WS/$t.log" | head -1)"
  else
    fail=1
    echo "[asan-ros] $t: FAILED ($WS/$t.log)" >&2
    grep -E "FAILED|ERROR|runtime error|AddressSanitizer|LeakSanitizer" "$WS/$t.log" | head -20 >&2 || true
  fi
done
echo "[asan-ros] $passed of ${#TESTS[@]} ROS-layer gtest binaries passed"
exit $fail
