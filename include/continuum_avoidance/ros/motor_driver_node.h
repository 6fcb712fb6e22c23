#pragma once
/// \file motor_driver_node.h
/// \brief motor_driver_node: bridges the tendon-motor link (core MotorDriver over SerialLink or CanLink) and ROS.
///
/// Publishes, for every state frame of the device: `motor_states` (sensor_msgs/JointState: names motor_0..,
/// position [rad] from the encoders, velocity [rad/s]) and `imu_k` for every segment end disk k = 0..n-1
/// (sensor_msgs/Imu: orientation in the world frame, angular_velocity [rad/s] in the IMU frame; stamped with the
/// host time of the frame in which that IMU last updated, so a silent IMU keeps an old stamp); `driver_state`
/// (MotorDriverState) on every change and at `state_rate`; `/diagnostics`.
/// Subscribes `motor_command` (sensor_msgs/JointState, velocity [rad/s] per motor, stamped by the controller) and
/// `controller_state` (ControllerState: a latched controller disables the motors).
/// Services (std_srvs/Trigger): `~enable` (HOLD -> ENABLED), `~disable`, `~estop` (latches in every state), `~reset`
/// (clears an e-stop or fault latch into HOLD; never resumes motion).
///
/// Safety (the core's promises, doc/motor_protocol.md): COMM_LOST after comm_lost_periods missing state periods,
/// reconnect with back-off into HOLD; a motor error bit stops all tendons together; commands stamped before the
/// last enable are never forwarded; with `use_sim_time` (bag replay) the port is never opened (state REFUSED, every
/// service refuses); on shutdown a stop and a disable are sent and the port is closed. `auto_enable` (simulation
/// only) enables once, at the first connection after start-up, never after a fault.
/// Parameters: config/motor_driver_node.yaml (node) and config/motor_driver.yaml loaded into `~driver` (link).

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <std_srvs/Trigger.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <continuum_avoidance/ControllerState.h>
#include <continuum_avoidance/MotorDriverState.h>

#include "continuum_avoidance/core/motor_driver.h"
#include "continuum_avoidance/ros/params.h"

namespace continuum_avoidance {

struct MotorDriverNodeOptions {
  MotorDriverOptions driver;          ///< ~driver/...: transport, port, timeouts (config/motor_driver.yaml)
  double poll_rate = 1000.0;          ///< [Hz] rate of the driver's poll loop (>= 2 / state_period)
  double state_rate = 20.0;           ///< [Hz] DriverState republication rate (also on every change)
  std::string imu_frame_prefix = "imu_";  ///< frame_id of imu_k is prefix + k
  bool auto_enable = false;           ///< enable once at the first connection (simulation only)
  int realtime_priority = 0;          ///< SCHED_FIFO priority of the node's threads (0: normal scheduling)

  /// \brief Reads and validates every key (node keys from `reader`, ~driver through MotorDriverOptions::fromYaml).
  static MotorDriverNodeOptions load(ParamReader& reader, const XmlRpc::XmlRpcValue& params);
};

class MotorDriverNode {
 public:
  MotorDriverNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  /// \brief Sends the stop and closes the port (if init() succeeded).
  ~MotorDriverNode();
  /// \brief Loads the parameters (false, with every problem logged, if any is invalid), starts the driver.
  bool init();

 private:
  using Clock = std::chrono::steady_clock;
  double now() const;  ///< the driver's clock: steady time [s]
  /// A ROS time [s] on the driver's clock (ROS time in this node is wall time: use_sim_time is refused).
  double toDriverTime(const ros::Time& t) const;
  ros::Time toRosTime(double driver_time) const;
  void onPoll(const ros::WallTimerEvent& e);
  void onCommand(const sensor_msgs::JointState::ConstPtr& msg);
  void onControllerState(const ControllerState::ConstPtr& msg);
  bool onEnable(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool onDisable(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool onEStop(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool onReset(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void publishFrame();
  void publishState(bool force);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  std::string describe() const;

  ros::NodeHandle nh_, pnh_;
  MotorDriverNodeOptions opt_;
  std::unique_ptr<MotorDriver> drv_;
  bool refused_sim_time_ = false;
  Clock::time_point t0_;
  uint64_t last_states_ = 0;
  uint8_t last_published_state_ = 255;
  std::string reason_override_;  ///< a node-level reason ("controller_latched") until the next driver event
  DriverReason last_reason_ = DriverReason::None;
  DriverState last_state_ = DriverState::Idle;
  ros::Time enable_stamp_;
  ros::WallTime last_state_pub_;
  bool auto_enable_pending_ = false;
  uint64_t commands_bad_ = 0, controller_disables_ = 0;
  Eigen::VectorXd pos_, vel_;
  sensor_msgs::JointState joint_msg_;
  std::vector<sensor_msgs::Imu> imu_msgs_;
  MotorDriverState state_msg_;

  ros::Publisher joint_pub_, state_pub_;
  std::vector<ros::Publisher> imu_pubs_;
  ros::Subscriber command_sub_, controller_sub_;
  ros::ServiceServer enable_srv_, disable_srv_, estop_srv_, reset_srv_;
  ros::WallTimer poll_timer_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
};

}  // namespace continuum_avoidance
