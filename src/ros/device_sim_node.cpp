#include "continuum_avoidance/ros/device_sim_node.h"

#include <poll.h>

#include <chrono>
#include <cmath>

#include "continuum_avoidance/ros/conversions.h"
#include "continuum_avoidance/ros/realtime.h"

namespace continuum_avoidance {

DeviceSimNodeOptions DeviceSimNodeOptions::load(ParamReader& r) {
  DeviceSimNodeOptions o;
  readRobotSource(r, o.scenario_file, o.robot_file, &o.initial_configuration);
  r.string("world_frame", o.world_frame);
  r.string("link_path", o.link_path);
  r.number("step_period", o.step_period, 0.0, 0.01, true);
  r.number("publish_rate", o.publish_rate, 0.0, 1000.0, true);
  DeviceSimOptions& d = o.device;
  r.number("motor_time_constant", d.motor_time_constant, 0.0, 10.0, true);
  r.number("max_motor_speed", d.max_motor_speed, 0.0, 1e4, true);
  r.number("counts_per_rev", d.counts_per_rev, 1.0, 1e9);
  r.number("spool_radius", d.spool_radius, 0.0, 1.0, true);
  r.number("state_period", d.state_period, 0.0, 1.0, true);
  r.boolean("reply_to_commands", d.reply_to_commands);
  r.number("watchdog_timeout", d.watchdog_timeout, 0.0, 10.0, true);
  r.number("physics_step", d.physics_step, 0.0, 0.01, true);
  r.number("imu_orientation_noise", d.imu_orientation_noise, 0.0, 0.1);
  r.number("imu_rate_noise", d.imu_rate_noise, 0.0, 1.0);
  std::vector<double> bias;
  if (r.numberList("imu_rate_bias", bias, 3)) d.imu_rate_bias = Eigen::Vector3d(bias[0], bias[1], bias[2]);
  if (r.numberList("imu_orientation_bias", bias, 3))
    d.imu_orientation_bias = Eigen::Vector3d(bias[0], bias[1], bias[2]);
  r.number("slack_tolerance", d.slack_tolerance, 0.0, 1.0);
  r.integer("realtime_priority", o.realtime_priority, 0, 99);
  int seed = 1;
  if (r.integer("seed", seed, 0, 2147483647)) d.seed = static_cast<uint32_t>(seed);
  r.checkKnownKeys({"robot_file", "scenario_file", "initial_configuration", "world_frame", "link_path", "step_period",
                    "publish_rate", "motor_time_constant", "max_motor_speed", "counts_per_rev", "spool_radius",
                    "state_period", "reply_to_commands", "watchdog_timeout", "physics_step", "imu_orientation_noise",
                    "imu_rate_noise", "imu_rate_bias", "imu_orientation_bias", "slack_tolerance", "seed", "pty_path",
                    "realtime_priority"});
  if (r.ok() && d.physics_step > d.state_period) r.add("physics_step", "must be <= state_period");
  return o;
}

DeviceSimNode::DeviceSimNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

DeviceSimNode::~DeviceSimNode() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

bool DeviceSimNode::init() {
  ParamReader reader(ParamReader::fetch(pnh_), pnh_.getNamespace());
  opt_ = DeviceSimNodeOptions::load(reader);
  if (!parametersValid(reader, "robot_sim")) return false;
  Eigen::VectorXd q;
  if (!loadSimulatorRobot("robot_sim", pnh_.getNamespace(), opt_.scenario_file, opt_.robot_file,
                          opt_.initial_configuration, model_, q))
    return false;
  try {
    sim_ = std::make_unique<DeviceSimulator>(*model_, opt_.device);
    sim_->setConfiguration(q);
    pty_ = std::make_unique<PtyDevice>(*sim_, opt_.link_path);
  } catch (const std::exception& e) {
    ROS_FATAL("robot_sim: cannot create the pty at %s: %s", opt_.link_path.c_str(), e.what());
    return false;
  }
  pnh_.setParam("pty_path", pty_->slavePath());
  path_pub_ = pnh_.advertise<std_msgs::String>("pty_path", 1, true);
  std_msgs::String p;
  p.data = pty_->slavePath();
  path_pub_.publish(p);
  true_pub_ = pnh_.advertise<Configuration>("true_configuration", 10);
  state_pub_ = pnh_.advertise<DeviceSimState>("state", 10);
  true_msg_.header.frame_id = opt_.world_frame;
  state_msg_.pty_path = pty_->slavePath();
  state_msg_.link_path = pty_->linkPath();
  thread_ = std::thread(&DeviceSimNode::run, this);
  timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / opt_.publish_rate), &DeviceSimNode::onPublish, this);
  std::string why;
  if (!setRealtimePriority(opt_.realtime_priority, why))
    ROS_WARN("robot_sim: realtime_priority %d not applied: %s", opt_.realtime_priority, why.c_str());
  ROS_INFO("robot_sim: %d motors, %d IMUs on %s (link %s), motor tau %.3f s, IMU noise %.1e rad", model_->numTendons(),
           model_->numSegments(), pty_->slavePath().c_str(), pty_->linkPath().c_str(),
           opt_.device.motor_time_constant, opt_.device.imu_orientation_noise);
  return true;
}

void DeviceSimNode::run() {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  const timespec wait{0, static_cast<long>(opt_.step_period * 1e9)};
  while (!stop_) {
    // Wake on host bytes (to reply at once) or after step_period for the physics and the periodic states.
    pollfd pfd{pty_->masterFd(), POLLIN, 0};
    ppoll(&pfd, 1, &wait, nullptr);
    std::lock_guard<std::mutex> lock(mutex_);
    pty_->step(std::chrono::duration<double>(Clock::now() - t0).count());
  }
}

void DeviceSimNode::onPublish(const ros::WallTimerEvent&) {
  Eigen::VectorXd q;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    q = sim_->configuration();
    DeviceSimState& s = state_msg_;
    s.enabled = sim_->enabled();
    s.estop_latched = sim_->estopLatched();
    s.watchdog_tripped = sim_->watchdogTripped();
    s.nonzero_commands = sim_->nonzeroCommands();
    s.frames_received = sim_->framesReceived();
    s.bad_frames_received = sim_->badFramesReceived();
    s.states_sent = sim_->statesSent();
    s.bytes_received = pty_->bytesReceived();
    s.motor_targets.assign(sim_->targets().data(), sim_->targets().data() + sim_->targets().size());
    s.motor_speeds.assign(sim_->motorSpeeds().data(), sim_->motorSpeeds().data() + sim_->motorSpeeds().size());
  }
  const ros::Time now = ros::Time::now();
  for (int k = 0; k < model_->numSegments(); ++k) q[2 * k] = std::min(q[2 * k], model_->segment(k).theta_max);
  true_msg_.header.stamp = now;
  configurationToMsg(q, true_msg_);
  true_pub_.publish(true_msg_);
  state_msg_.header.stamp = now;
  state_pub_.publish(state_msg_);
}

}  // namespace continuum_avoidance
