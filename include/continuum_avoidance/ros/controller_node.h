#pragma once
/// \file controller_node.h
/// \brief controller_node: the dual-loop IMU attitude controller (core AttitudeController) between the tracker and
/// the motor driver.
///
/// Subscribes `setpoint` (Configuration, from the tracker), `imu_k` (sensor_msgs/Imu, k = 0..n-1: segment k's end
/// disk, orientation in the world frame, rates in the IMU frame), `motor_states` (sensor_msgs/JointState: encoder
/// positions [rad], speeds [rad/s]) and `driver_state` (MotorDriverState). Publishes `motor_command`
/// (sensor_msgs/JointState, velocity [rad/s] per motor, stamped with the step's time), `measured_configuration`
/// (Configuration from the IMUs, core configurationFromImus(), at `measured_configuration_rate`), `controller_state`
/// (ControllerState, at once on every change of status or latch, else at `state_rate`) and `/diagnostics`.
///
/// Timing: one control step per `motor_states` message (the device's 500 Hz state frames), at the message's stamp,
/// so that the step's dt is the device's period whatever the ROS scheduling. Each setpoint starts a ramp to it over
/// `setpoint_period` (SetpointInterpolator: the slope is the controller's velocity feed-forward).
/// Safety: the controller steps only while the driver is ENABLED; every new enable (a new
/// MotorDriverState.enable_stamp) resets it (integrators, latch) and discards older setpoints: it then holds the
/// measured configuration until a new setpoint arrives. An invalid setpoint (NaN, wrong size, theta out of range), a
/// bad or stale IMU, bad motor feedback or a large dt latch it: zero commands, and `controller_state.latched` makes
/// the driver disable the motors; only a new ~enable resumes.
/// Parameters: config/controller_node.yaml (node) and config/controller.yaml loaded into `~controller` (gains).

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>

#include <memory>
#include <string>
#include <vector>

#include <continuum_avoidance/Configuration.h>
#include <continuum_avoidance/ControllerState.h>
#include <continuum_avoidance/MotorDriverState.h>

#include "continuum_avoidance/core/attitude_controller.h"
#include "continuum_avoidance/core/setpoint_interpolator.h"
#include "continuum_avoidance/ros/params.h"

namespace continuum_avoidance {

struct ControllerNodeOptions {
  std::string robot_file;                  ///< robot file; required unless scenario_file is given
  std::string scenario_file;               ///< optional: the robot (with its robot_base) of this scenario
  std::string world_frame;                 ///< frame_id of measured_configuration; required
  double setpoint_period = 0.01;           ///< [s] ramp duration of each setpoint (the tracker's period)
  double measured_configuration_rate = 100.0;  ///< [Hz] publication rate of measured_configuration
  double driver_state_timeout = 0.5;       ///< [s] a driver_state older than this: not ENABLED (no steps)
  double state_rate = 50.0;                ///< [Hz] controller_state rate (and at once on every change)
  int realtime_priority = 0;               ///< SCHED_FIFO priority of the node's threads (0: normal scheduling)
  AttitudeControllerOptions controller;    ///< ~controller/...: gains and guards (config/controller.yaml)

  static ControllerNodeOptions load(ParamReader& reader, const XmlRpc::XmlRpcValue& params);
};

class ControllerNode {
 public:
  ControllerNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  bool init();

 private:
  void onSetpoint(const Configuration::ConstPtr& msg);
  void onImu(const sensor_msgs::Imu::ConstPtr& msg, int k);
  void onMotorStates(const sensor_msgs::JointState::ConstPtr& msg);
  void onDriverState(const MotorDriverState::ConstPtr& msg);
  void publishState(const ros::Time& stamp, uint8_t status);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  ros::NodeHandle nh_, pnh_;
  ControllerNodeOptions opt_;
  std::shared_ptr<const RobotModel> model_;
  std::unique_ptr<AttitudeController> ctl_;
  std::unique_ptr<ControllerResult> res_;
  std::unique_ptr<SetpointInterpolator> interp_;
  int n_ = 0, m_ = 0;
  std::vector<ImuSample> imus_;
  std::vector<bool> imu_seen_;
  Eigen::VectorXd pos_, vel_, sp_, ff_, q_meas_, nan_q_;
  bool driver_enabled_ = false;
  ros::Time driver_state_received_, enable_stamp_, reset_for_enable_;
  ros::Time last_measured_pub_, last_state_pub_;
  uint64_t setpoints_rejected_ = 0, motor_states_rejected_ = 0;
  std::string last_setpoint_problem_;
  uint8_t last_status_ = ControllerState::IDLE;
  sensor_msgs::JointState cmd_msg_;
  Configuration measured_msg_;
  ControllerState state_msg_;

  ros::Subscriber setpoint_sub_, motor_sub_, driver_sub_;
  std::vector<ros::Subscriber> imu_subs_;
  ros::Publisher cmd_pub_, measured_pub_, state_pub_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
};

}  // namespace continuum_avoidance
