#pragma once
/// \file device_sim_node.h
/// \brief robot_sim: the hardware-in-the-loop robot. Plays the prototype's motor/IMU microcontroller on a
/// pseudo-terminal (core DeviceSimulator behind PtyDevice: first-order motors, encoders, tendons -> configuration
/// through the inverse tendon map, IMUs from FK with noise, the 100 ms device watchdog), so that
/// motor_driver_node talks to it exactly as to the real device. (The kinematic simulator of issue 5 is
/// robot_sim_node; `sim.launch hil:=true` replaces it with this one.)
///
/// The pty is stepped by its own thread (woken by host bytes, else every `step_period`), on the steady clock.
/// Publishes `~pty_path` (std_msgs/String, latched: the slave path; also set as the parameter `~pty_path`),
/// `~true_configuration` (Configuration: the device's TRUE configuration, never seen by the host side; for
/// independent checks and rviz) and `~state` (DeviceSimState) at `publish_rate`.
/// Parameters: config/robot_sim.yaml.

#include <ros/ros.h>
#include <std_msgs/String.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <continuum_avoidance/Configuration.h>
#include <continuum_avoidance/DeviceSimState.h>

#include "continuum_avoidance/core/device_sim.h"
#include "continuum_avoidance/ros/params.h"

namespace continuum_avoidance {

struct DeviceSimNodeOptions {
  std::string robot_file;      ///< robot file; required unless scenario_file is given
  std::string scenario_file;   ///< optional: the robot and the initial configuration of this scenario
  std::vector<double> initial_configuration;  ///< [rad] theta_1, phi_1, ...; required unless scenario_file
  std::string world_frame;     ///< frame_id of true_configuration; required
  std::string link_path;       ///< symlink to the pty's slave that the driver opens; required
  double step_period = 0.0005; ///< [s] longest sleep of the pty thread between steps
  double publish_rate = 100.0; ///< [Hz] true_configuration and state
  int realtime_priority = 0;   ///< SCHED_FIFO priority of the node's threads (0: normal scheduling)
  DeviceSimOptions device;     ///< motor_time_constant, noise, state_period, watchdog, ...

  static DeviceSimNodeOptions load(ParamReader& reader);
};

class DeviceSimNode {
 public:
  DeviceSimNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  /// \brief Stops the pty thread and closes the pty (the driver sees a hang-up).
  ~DeviceSimNode();
  bool init();

 private:
  void run();
  void onPublish(const ros::WallTimerEvent& e);

  ros::NodeHandle nh_, pnh_;
  DeviceSimNodeOptions opt_;
  std::shared_ptr<const RobotModel> model_;
  std::unique_ptr<DeviceSimulator> sim_;
  std::unique_ptr<PtyDevice> pty_;
  std::mutex mutex_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  Configuration true_msg_;
  DeviceSimState state_msg_;
  ros::Publisher path_pub_, true_pub_, state_pub_;
  ros::WallTimer timer_;
};

}  // namespace continuum_avoidance
