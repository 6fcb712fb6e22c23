#include "continuum_avoidance/ros/frames.h"

namespace continuum_avoidance {

RobotFrameNames robotFrameNames(const RobotModel& model, const std::string& prefix) {
  RobotFrameNames n;
  n.base = prefix + "base";
  n.tip = prefix + "tip";
  for (int i = 0; i < model.numDisks(); ++i) n.disks.push_back(prefix + "disk_" + std::to_string(i + 1));
  return n;
}

}  // namespace continuum_avoidance
