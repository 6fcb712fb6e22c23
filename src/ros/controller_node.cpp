#include "continuum_avoidance/ros/controller_node.h"

#include <yaml-cpp/yaml.h>

#include <cmath>

#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/ros/conversions.h"
#include "continuum_avoidance/ros/realtime.h"

namespace continuum_avoidance {

ControllerNodeOptions ControllerNodeOptions::load(ParamReader& r, const XmlRpc::XmlRpcValue& params) {
  ControllerNodeOptions o;
  readRobotSource(r, o.scenario_file, o.robot_file);
  r.string("world_frame", o.world_frame);
  r.number("setpoint_period", o.setpoint_period, 0.0, 1.0, true);
  r.number("measured_configuration_rate", o.measured_configuration_rate, 0.0, 10000.0, true);
  r.number("driver_state_timeout", o.driver_state_timeout, 0.0, 10.0, true);
  r.number("state_rate", o.state_rate, 0.0, 10000.0, true);
  r.integer("realtime_priority", o.realtime_priority, 0, 99);
  r.checkKnownKeys({"robot_file", "scenario_file", "world_frame", "setpoint_period", "measured_configuration_rate",
                    "driver_state_timeout", "state_rate", "realtime_priority", "controller"});
  XmlRpc::XmlRpcValue& p = const_cast<XmlRpc::XmlRpcValue&>(params);
  if (params.getType() != XmlRpc::XmlRpcValue::TypeStruct || !p.hasMember("controller")) {
    r.add("controller", "missing (load config/controller.yaml into the node's ~controller namespace)");
  } else {
    try {
      o.controller = AttitudeControllerOptions::fromYaml(xmlRpcToYaml(p["controller"]), "controller");
    } catch (const ConfigError& e) {
      r.add("controller", e.what());
    }
  }
  return o;
}

ControllerNode::ControllerNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

bool ControllerNode::init() {
  static_assert(static_cast<int>(ControllerStatus::Latched) == 8, "ControllerState.msg constants follow the enum");
  const XmlRpc::XmlRpcValue params = ParamReader::fetch(pnh_);
  ParamReader reader(params, pnh_.getNamespace());
  opt_ = ControllerNodeOptions::load(reader, params);
  if (!parametersValid(reader, "controller_node")) return false;
  try {
    model_ = loadNodeRobot(opt_.robot_file, opt_.scenario_file);
    ctl_ = std::make_unique<AttitudeController>(*model_, opt_.controller);
  } catch (const std::exception& e) {
    ROS_FATAL("controller_node: %s", e.what());
    return false;
  }
  n_ = model_->numSegments();
  m_ = model_->numTendons();
  res_ = std::make_unique<ControllerResult>(ctl_->makeResult());
  interp_ = std::make_unique<SetpointInterpolator>(n_);
  imus_.assign(n_, ImuSample());
  imu_seen_.assign(n_, false);
  pos_ = vel_ = Eigen::VectorXd::Zero(m_);
  sp_ = ff_ = q_meas_ = Eigen::VectorXd::Zero(2 * n_);
  nan_q_ = Eigen::VectorXd::Constant(2 * n_, std::nan(""));
  cmd_msg_.name.resize(m_);
  for (int i = 0; i < m_; ++i) cmd_msg_.name[i] = "motor_" + std::to_string(i);
  cmd_msg_.velocity.assign(m_, 0.0);
  measured_msg_.header.frame_id = opt_.world_frame;
  state_msg_.attitude_error.assign(n_, 0.0);

  cmd_pub_ = nh_.advertise<sensor_msgs::JointState>("motor_command", 10);
  measured_pub_ = nh_.advertise<Configuration>("measured_configuration", 10);
  state_pub_ = nh_.advertise<ControllerState>("controller_state", 10);
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  for (int k = 0; k < n_; ++k)
    imu_subs_.push_back(nh_.subscribe<sensor_msgs::Imu>("imu_" + std::to_string(k), 10,
                                                        [this, k](const sensor_msgs::Imu::ConstPtr& m) { onImu(m, k); },
                                                        ros::VoidConstPtr(), hints));
  setpoint_sub_ = nh_.subscribe("setpoint", 10, &ControllerNode::onSetpoint, this, hints);
  motor_sub_ = nh_.subscribe("motor_states", 10, &ControllerNode::onMotorStates, this, hints);
  driver_sub_ = nh_.subscribe("driver_state", 10, &ControllerNode::onDriverState, this, hints);
  updater_ = std::make_unique<diagnostic_updater::Updater>(nh_, pnh_);
  updater_->setHardwareID("continuum_avoidance_controller");
  updater_->add("attitude controller", this, &ControllerNode::diagnose);
  std::string why;
  if (!setRealtimePriority(opt_.realtime_priority, why))
    ROS_WARN("controller_node: realtime_priority %d not applied: %s", opt_.realtime_priority, why.c_str());
  ROS_INFO("controller_node: %d segments, %d motors, setpoint ramp %.3f s", n_, m_, opt_.setpoint_period);
  return true;
}

void ControllerNode::onSetpoint(const Configuration::ConstPtr& msg) {
  const double now = ros::Time::now().toSec();
  Eigen::VectorXd q;
  std::string why;
  if (!configurationFromMsg(*model_, *msg, q, why)) {
    // Never ignored, never clamped: the controller latches on it (zero commands, the driver disables).
    ++setpoints_rejected_;
    last_setpoint_problem_ = why;
    interp_->set(now, nan_q_, now);
    ROS_ERROR_THROTTLE(1.0, "controller_node: invalid setpoint (%s): stopping; ~enable the driver to resume",
                       why.c_str());
    return;
  }
  interp_->set(now, q, now + opt_.setpoint_period);
}

void ControllerNode::onImu(const sensor_msgs::Imu::ConstPtr& msg, int k) {
  ImuSample& s = imus_[k];
  s.q = Eigen::Quaterniond(msg->orientation.w, msg->orientation.x, msg->orientation.y, msg->orientation.z);
  s.angular_velocity = Eigen::Vector3d(msg->angular_velocity.x, msg->angular_velocity.y, msg->angular_velocity.z);
  s.stamp = msg->header.stamp.isZero() ? -1.0 : msg->header.stamp.toSec();  // zero stamp: never received
  imu_seen_[k] = true;
}

void ControllerNode::onDriverState(const MotorDriverState::ConstPtr& msg) {
  driver_state_received_ = ros::Time::now();
  driver_enabled_ = msg->state == MotorDriverState::ENABLED;
  enable_stamp_ = msg->enable_stamp;
}

void ControllerNode::onMotorStates(const sensor_msgs::JointState::ConstPtr& msg) {
  const ros::Time stamp = msg->header.stamp;
  if (static_cast<int>(msg->position.size()) != m_ || static_cast<int>(msg->velocity.size()) != m_) {
    ++motor_states_rejected_;
    ROS_WARN_THROTTLE(1.0, "controller_node: motor_states with %zu/%zu values, expected %d", msg->position.size(),
                      msg->velocity.size(), m_);
    return;
  }
  for (int i = 0; i < m_; ++i) pos_[i] = msg->position[i], vel_[i] = msg->velocity[i];
  // The measured configuration (for the tracker), whatever the driver's state.
  bool all_imus = true;
  for (int k = 0; k < n_; ++k) all_imus = all_imus && imu_seen_[k];
  const bool have_meas = all_imus && configurationFromImus(*model_, imus_.data(), q_meas_);
  if (have_meas && (last_measured_pub_.isZero() || stamp < last_measured_pub_ ||
                    (stamp - last_measured_pub_).toSec() >= 1.0 / opt_.measured_configuration_rate - 1e-4)) {
    last_measured_pub_ = stamp;
    // Keep theta within [0, theta_max] for the message (IMU noise at a limit); the controller uses the raw IMUs.
    for (int k = 0; k < n_; ++k) q_meas_[2 * k] = std::min(q_meas_[2 * k], model_->segment(k).theta_max);
    measured_msg_.header.stamp = stamp;
    configurationToMsg(q_meas_, measured_msg_);
    measured_pub_.publish(measured_msg_);
  }
  const bool enabled = driver_enabled_ && !driver_state_received_.isZero() &&
                       (ros::Time::now() - driver_state_received_).toSec() < opt_.driver_state_timeout;
  if (!enabled) {
    publishState(stamp, ControllerState::IDLE);
    return;
  }
  if (enable_stamp_ != reset_for_enable_) {
    // A new enable: start from zero and from the measured configuration; older setpoints are discarded.
    ctl_->reset();
    interp_->clear();
    reset_for_enable_ = enable_stamp_;
  }
  const double t = stamp.toSec();
  if (!interp_->hasSetpoint()) {
    if (!have_meas) {
      publishState(stamp, ControllerState::IDLE);
      return;
    }
    interp_->set(t, q_meas_, t);  // hold the measured configuration
  }
  interp_->evaluate(t, sp_, ff_);
  const ControllerStatus st = ctl_->step(t, sp_, ff_, imus_.data(), pos_, vel_, *res_);
  cmd_msg_.header.stamp = stamp;
  for (int i = 0; i < m_; ++i) cmd_msg_.velocity[i] = st == ControllerStatus::Ok ? res_->command[i] : 0.0;
  cmd_pub_.publish(cmd_msg_);
  if (ctl_->latched() && last_status_ != ControllerState::LATCHED && st != ControllerStatus::Latched)
    ROS_ERROR("controller_node: latched: %s (index %d)", controllerStatusName(st), res_->bad_index);
  publishState(stamp, static_cast<uint8_t>(st));
}

void ControllerNode::publishState(const ros::Time& stamp, uint8_t status) {
  ControllerState& s = state_msg_;
  s.header.stamp = stamp;
  s.status = status;
  s.status_name = status == ControllerState::IDLE ? "IDLE" : controllerStatusName(static_cast<ControllerStatus>(status));
  s.latched = ctl_->latched();
  s.latched_cause = ctl_->latched() ? controllerStatusName(ctl_->latchedCause()) : "";
  s.bad_index = ctl_->latched() ? ctl_->latchedIndex() : -1;
  s.reset_for_enable = reset_for_enable_;
  for (int k = 0; k < n_; ++k) s.attitude_error[k] = status == ControllerState::OK ? res_->attitude_error.col(k).norm() : 0.0;
  s.steps = ctl_->counters().steps, s.ok_steps = ctl_->counters().ok_steps, s.latches = ctl_->counters().latches;
  s.setpoints_rejected = setpoints_rejected_;
  // At once on a change of status or latch (the driver acts on a latch at once), else at state_rate.
  const uint8_t key = ctl_->latched() ? static_cast<uint8_t>(ControllerState::LATCHED) : status;
  const bool changed = key != last_status_;
  last_status_ = key;
  if (!changed && !last_state_pub_.isZero() && stamp >= last_state_pub_ &&
      (stamp - last_state_pub_).toSec() < 1.0 / opt_.state_rate)
    return;
  last_state_pub_ = stamp;
  state_pub_.publish(s);
  updater_->update();
}

void ControllerNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  using diagnostic_msgs::DiagnosticStatus;
  const ControllerState& s = state_msg_;
  stat.summary(s.latched ? DiagnosticStatus::ERROR : DiagnosticStatus::OK,
               s.latched ? "latched: " + s.latched_cause : s.status_name);
  stat.add("status", s.status_name);
  stat.add("latched cause", s.latched_cause);
  stat.add("bad index", s.bad_index);
  stat.add("steps", s.steps);
  stat.add("ok steps", s.ok_steps);
  stat.add("latches", s.latches);
  stat.add("setpoints rejected", setpoints_rejected_);
  stat.add("last setpoint problem", last_setpoint_problem_);
  stat.add("motor_states rejected", motor_states_rejected_);
  stat.add("speed-limited steps", ctl_->counters().speed_limited);
  stat.add("saturated motor-steps", ctl_->counters().command_saturated);
}

}  // namespace continuum_avoidance
