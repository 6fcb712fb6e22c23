#!/usr/bin/env bash
# The demo command: install, build, then track the default scenario offline (no ROS master needed): prints the run's
# summary, writes the per-step CSV and a plot.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
bash "$REPO_DIR/scripts/build.sh"
ca_source_workspace
SCENARIO="${1:-sim2a_multiple_obstacles}"
OUT="$WS_DIR/demo"
mkdir -p "$OUT"
CLI="$WS_DIR/devel/lib/continuum_avoidance/cr_cli"
echo "[demo] forward kinematics of the prototype (config/robot.yaml) at q = [0.6 0 0.5 2.0 0.4 -2.0]:"
"$CLI" fk --robot "$REPO_DIR/config/robot.yaml" --q "0.6 0.0 0.5 2.0 0.4 -2.0" | head -3
echo
echo "[demo] tracking scenario $SCENARIO (config/scenarios/$SCENARIO.yaml) with the offline runner:"
"$CLI" track "$REPO_DIR/config/scenarios/$SCENARIO.yaml" --out "$OUT/$SCENARIO.csv" --summary "$OUT/$SCENARIO.json"
/usr/bin/python3 "$REPO_DIR/scripts/plot_run.py" "$OUT/$SCENARIO.csv" "$OUT/$SCENARIO.png" --margin 0.005 \
  --title "$SCENARIO (offline runner)"
echo "[demo] per-step CSV: $OUT/$SCENARIO.csv   summary: $OUT/$SCENARIO.json   plot: $OUT/$SCENARIO.png"
