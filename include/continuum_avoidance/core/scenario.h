#pragma once
/// \file scenario.h
/// \brief Scenario files (doc/scenario_format.md): a scene plus the robot, control period, margin, limits, initial
/// configuration and the trajectory (one target per control step).

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "continuum_avoidance/core/obstacle.h"
#include "continuum_avoidance/core/robot_model.h"
#include "continuum_avoidance/core/tracker.h"

namespace continuum_avoidance {

/// \brief A parsed scenario.
struct Scenario {
  std::string name;
  std::string source;            ///< file it was loaded from
  std::string robot_file;        ///< resolved robot file
  std::shared_ptr<const RobotModel> robot;  ///< the robot (shared: trackers keep a reference to it)
  TrackerOptions tracker;        ///< dt, safety_margin, limits from the file
  Eigen::VectorXd initial_configuration;  ///< [theta_1, phi_1, ...]
  std::string trajectory_type;   ///< circle | heart | waypoints | region
  std::vector<Eigen::Vector3d> targets;   ///< one per control step [m, world] (point modes)
  std::vector<Region> regions;            ///< one per control step (region mode)
  Scene scene;
  /// \brief Number of control steps.
  size_t steps() const { return trajectory_type == "region" ? regions.size() : targets.size(); }
};

/// \brief Loads a scenario; throws ConfigError naming file, key and problem. Obstacles that fail validation make
/// the whole scenario invalid (a regression scenario must load exactly as written).
Scenario loadScenarioFile(const std::string& path);

}  // namespace continuum_avoidance
