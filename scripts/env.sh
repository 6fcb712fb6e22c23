# Sourced by the other scripts: puts the system Python first (a pyenv python3 earlier on PATH lacks the ROS
# modules), finds ROS (Debian's packages under /usr, or Noetic under /opt/ros/noetic) and names the workspace.
REPO_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WS_DIR="${CA_WS_DIR:-$REPO_DIR/.ws}"
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
export PYTHON_EXECUTABLE=/usr/bin/python3
if [ -f /opt/ros/noetic/setup.bash ]; then
  # Ubuntu 20.04 + ROS Noetic: use it when present (never required)
  set +u; source /opt/ros/noetic/setup.bash; set -u
fi
export ROS_HOME="${ROS_HOME:-$WS_DIR/ros_home}"
export ROS_LOG_DIR="${ROS_LOG_DIR:-$ROS_HOME/log}"
# Distinct master port per workspace so that tests never meet another roscore on this machine.
export ROS_MASTER_URI="${ROS_MASTER_URI_OVERRIDE:-http://localhost:${CA_MASTER_PORT:-11411}}"

ca_source_workspace() {
  set +u
  # shellcheck disable=SC1091
  source "$WS_DIR/devel/setup.bash"
  set -u
  export PATH="/usr/bin:/bin:$PATH"
}
