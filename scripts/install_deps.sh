#!/usr/bin/env bash
# Installs every Debian 12 package this stack needs to build, test, benchmark and visualise.
# Idempotent: packages already present are skipped by a quick dpkg check.
# On Ubuntu 20.04 with ROS Noetic in /opt/ros/noetic, use rosdep instead:
#   rosdep install --from-paths . --ignore-src -y
set -euo pipefail

if [ -f /opt/ros/noetic/setup.bash ]; then
  echo "[install_deps] ROS Noetic found in /opt/ros/noetic: use 'rosdep install --from-paths . --ignore-src -y'; nothing to do here."
  exit 0
fi

PKGS=(
  build-essential cmake pkg-config git
  # ROS 1 from Debian
  ros-core-dev catkin libroscpp-dev rosbash python3-rostest python3-rospy python3-roslaunch
  python3-rosbag python3-rostopic python3-rosnode python3-rosservice python3-rosparam ros-message-generation ros-message-runtime python3-genmsg python3-gencpp python3-genpy
  libstd-msgs-dev libgeometry-msgs-dev libsensor-msgs-dev libvisualization-msgs-dev libdiagnostic-msgs-dev libstd-srvs-dev
  python3-std-msgs python3-std-srvs python3-geometry-msgs python3-sensor-msgs python3-visualization-msgs python3-diagnostic-msgs
  libtf2-dev libtf2-ros-dev libtf2-geometry-msgs-dev libtf2-msgs-dev python3-tf2-ros
  libdiagnostic-updater-dev libinteractive-markers-dev librosbag-dev
  rviz librviz-dev liburdfdom-dev liburdfdom-headers-dev
  # core dependencies
  libeigen3-dev libccd-dev libnlopt-cxx-dev libnlopt-dev libyaml-cpp-dev
  # tests, benchmarks, plots, screenshots
  libgtest-dev googletest libbenchmark-dev libfcl-dev
  python3-matplotlib python3-numpy python3-yaml
  xvfb libgl1-mesa-dri imagemagick x11-utils rt-tests
  clang-14 libclang-rt-14-dev
)

missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "[install_deps] all ${#PKGS[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "[install_deps] installing ${#missing[@]} missing packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" > /tmp/continuum_avoidance_apt.log 2>&1 || {
  echo "[install_deps] apt-get install failed; last lines of /tmp/continuum_avoidance_apt.log:" >&2
  tail -30 /tmp/continuum_avoidance_apt.log >&2
  exit 1
}
echo "[install_deps] done"
