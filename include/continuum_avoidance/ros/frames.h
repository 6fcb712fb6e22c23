#pragma once
/// \file frames.h
/// \brief tf frame names of the robot, shared by kinematics_node and the URDF (cr_cli urdf --prefix): the base
/// `<prefix>base`, disks `<prefix>disk_<i>` (i = 1..numDisks, base to tip) and the tip `<prefix>tip`.

#include <string>
#include <vector>

#include "continuum_avoidance/core/robot_model.h"

namespace continuum_avoidance {

struct RobotFrameNames {
  std::string base;                ///< robot base frame (child of the world frame)
  std::vector<std::string> disks;  ///< one per disk, base to tip (children of the base frame)
  std::string tip;                 ///< tip frame (child of the base frame)
};

/// \brief The frame names for `model` with `prefix` (default "cr_").
RobotFrameNames robotFrameNames(const RobotModel& model, const std::string& prefix);

}  // namespace continuum_avoidance
