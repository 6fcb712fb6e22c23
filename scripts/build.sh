#!/usr/bin/env bash
# Installs what is missing, then builds the package in the git-ignored workspace .ws/ (catkin_make, Release).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
bash "$REPO_DIR/scripts/install_deps.sh"
mkdir -p "$WS_DIR/src"
[ -e "$WS_DIR/src/continuum_avoidance" ] || ln -s "$REPO_DIR" "$WS_DIR/src/continuum_avoidance"
cd "$WS_DIR"
JOBS="${CA_JOBS:-$(nproc)}"
echo "[build] catkin_make in $WS_DIR (-j$JOBS)"
if ! catkin_make -j"$JOBS" -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release \
     -DCATKIN_ENABLE_TESTING=ON "$@" > "$WS_DIR/build.log" 2>&1; then
  grep -E "error|Error|FATAL" "$WS_DIR/build.log" | head -40 >&2 || true
  echo "[build] FAILED: full log in $WS_DIR/build.log" >&2
  exit 1
fi
echo "[build] ok"
