#!/usr/bin/env bash
# Builds the core-only configuration (no catkin) with AddressSanitizer + UndefinedBehaviorSanitizer
# (-DCA_CORE_ONLY=ON -DCA_SANITIZE=ON) in a separate build directory and runs every gtest with ctest.
# Exits non-zero on a build failure, a failing test or a sanitizer report.
#   scripts/run_sanitized_tests.sh   (env CA_SAN_BUILD_DIR overrides the build directory, CA_JOBS the parallelism)
set -euo pipefail
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
REPO_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${CA_SAN_BUILD_DIR:-/tmp/ca_asan_$(id -u)_$(basename "$REPO_DIR")_$(printf %s "$REPO_DIR" | md5sum | cut -c1-8)}"
JOBS="${CA_JOBS:-2}"
echo "[asan] configuring $BUILD"
cmake -S "$REPO_DIR" -B "$BUILD" -DCA_CORE_ONLY=ON -DCA_SANITIZE=ON -DCA_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  > "$BUILD.configure.log" 2>&1 || { tail -30 "$BUILD.configure.log" >&2; exit 1; }
echo "[asan] building (-j$JOBS)"
cmake --build "$BUILD" -j"$JOBS" > "$BUILD.build.log" 2>&1 || { grep -E "error" "$BUILD.build.log" | head -30 >&2; exit 1; }
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
echo "[asan] running ctest"
cd "$BUILD"
ctest --output-on-failure -j"$JOBS"
echo "[asan] ok"
