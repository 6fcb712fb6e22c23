#!/usr/bin/env bash
# The ROS demo: builds, then runs sim.launch on a scenario (default sim2a_multiple_obstacles).
#  - with a display ($DISPLAY set): rviz opens; the trajectory loops until Ctrl-C.
#  - without one: headless, one pass of the trajectory, then a metrics table (steps, error, min clearance,
#    solve-time median/p99/max, statuses), the per-step CSV and the plot of scripts/plot_run.py.
# usage: scripts/demo_sim.sh [SCENARIO]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
bash "$REPO_DIR/scripts/build.sh"
ca_source_workspace
SCENARIO="${1:-sim2a_multiple_obstacles}"
OUT="$WS_DIR/demo"
mkdir -p "$OUT"
PORT="${CA_MASTER_PORT:-11411}"
export ROS_MASTER_URI="http://localhost:$PORT"
if [ -n "${DISPLAY:-}" ]; then
  echo "[demo] sim.launch scenario:=$SCENARIO with rviz (Ctrl-C to stop)"
  exec roslaunch -p "$PORT" continuum_avoidance sim.launch scenario:="$SCENARIO" rviz:=true loop:=true
fi
echo "[demo] no DISPLAY: sim.launch scenario:=$SCENARIO headless; metrics at the end of the trajectory"
CSV="$OUT/${SCENARIO}_ros.csv"
rm -f "${CSV%.csv}_metrics.txt"
set +e
roslaunch -p "$PORT" continuum_avoidance sim.launch scenario:="$SCENARIO" rviz:=false metrics:=true \
  metrics_csv:="$CSV" plot:="$OUT/${SCENARIO}_ros.png" > "$OUT/${SCENARIO}_ros.log" 2>&1
set -e
if [ ! -f "${CSV%.csv}_metrics.txt" ]; then
  echo "[demo] the run produced no metrics; last lines of $OUT/${SCENARIO}_ros.log:" >&2
  tail -30 "$OUT/${SCENARIO}_ros.log" >&2
  exit 1
fi
cat "${CSV%.csv}_metrics.txt"
echo "[demo] CSV: $CSV   plot: $OUT/${SCENARIO}_ros.png   log: $OUT/${SCENARIO}_ros.log"
