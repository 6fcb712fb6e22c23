#!/usr/bin/env bash
# The demo command: install, build, run the default demo.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
bash "$REPO_DIR/scripts/build.sh"
ca_source_workspace
Q="0.6 0.0 0.5 2.0 0.4 -2.0"
echo "[demo] forward kinematics of the prototype (config/robot.yaml) at q = [$Q] (theta, phi per segment, rad):"
"$WS_DIR/devel/lib/continuum_avoidance/cr_cli" fk --robot "$REPO_DIR/config/robot.yaml" --q "$Q"
