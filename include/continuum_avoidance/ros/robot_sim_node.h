#pragma once
/// \file robot_sim_node.h
/// \brief robot_sim_node: a kinematic robot simulator for sim.launch. The measured configuration follows the
/// setpoint exactly, or with a first-order lag per (u, v) coordinate (time constant lag_time_constant [s]).
///
/// Subscribes `setpoint` (Configuration); publishes `measured_configuration` (Configuration) at `rate` [Hz],
/// stamped with the current ROS time. Invalid setpoints (wrong size, NaN, theta outside the limits) are rejected,
/// counted and ignored. Parameters: config/robot_sim_node.yaml.

#include <ros/ros.h>

#include <memory>
#include <string>

#include <continuum_avoidance/Configuration.h>

#include "continuum_avoidance/core/robot_model.h"
#include "continuum_avoidance/ros/params.h"
#include "continuum_avoidance/ros/time_jump.h"

namespace continuum_avoidance {

struct RobotSimNodeOptions {
  std::string robot_file;            ///< robot file; required unless scenario_file is given (then the scenario's)
  std::string scenario_file;         ///< optional: the initial configuration and robot come from this scenario
  std::string world_frame;           ///< required
  double rate = 100.0;               ///< [Hz] publication rate of the measured configuration; required
  double lag_time_constant = 0.0;    ///< [s] first-order lag (0: the measured configuration equals the setpoint)
  std::vector<double> initial_configuration;  ///< [rad] theta_1, phi_1, ...; required unless scenario_file

  static RobotSimNodeOptions load(ParamReader& reader);
};

class RobotSimNode {
 public:
  RobotSimNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool init();

 private:
  void onSetpoint(const Configuration::ConstPtr& msg);
  void onTimer(const ros::TimerEvent& e);

  ros::NodeHandle nh_, pnh_;
  RobotSimNodeOptions opt_;
  std::shared_ptr<const RobotModel> model_;
  Eigen::VectorXd uv_, uv_setpoint_, q_;
  bool have_setpoint_ = false;
  ros::Time last_time_;
  TimeJumpDetector jump_;
  ros::Subscriber sub_;
  ros::Publisher pub_;
  ros::Timer timer_;
  Configuration msg_;
  uint64_t rejected_ = 0;
};

}  // namespace continuum_avoidance
