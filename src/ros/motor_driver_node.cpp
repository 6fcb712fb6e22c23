#include "continuum_avoidance/ros/motor_driver_node.h"

#include <yaml-cpp/yaml.h>

#include <atomic>
#include <cmath>
#include <csignal>

#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/ros/realtime.h"

namespace continuum_avoidance {

namespace {
/// Set by SIGINT / SIGTERM; the poll loop sends the stop at once (ROS's own handler would first wind down the spinner,
/// which can take longer than the device's 100 ms watchdog).
std::atomic<bool> g_stop_requested{false};
void onStopSignal(int) { g_stop_requested = true; }
/// The MotorDriverState.msg constants follow the core enum's order (static_assert in init()).
uint8_t stateCode(DriverState s) { return static_cast<uint8_t>(s); }
}  // namespace

MotorDriverNodeOptions MotorDriverNodeOptions::load(ParamReader& r, const XmlRpc::XmlRpcValue& params) {
  MotorDriverNodeOptions o;
  r.number("poll_rate", o.poll_rate, 1.0, 100000.0);
  r.number("state_rate", o.state_rate, 0.1, 1000.0);
  r.string("imu_frame_prefix", o.imu_frame_prefix);
  r.boolean("auto_enable", o.auto_enable);
  r.integer("realtime_priority", o.realtime_priority, 0, 99);
  r.checkKnownKeys({"poll_rate", "state_rate", "imu_frame_prefix", "auto_enable", "realtime_priority", "driver"});
  XmlRpc::XmlRpcValue& p = const_cast<XmlRpc::XmlRpcValue&>(params);
  if (params.getType() != XmlRpc::XmlRpcValue::TypeStruct || !p.hasMember("driver")) {
    r.add("driver", "missing (load config/motor_driver.yaml into the node's ~driver namespace)");
  } else {
    try {
      o.driver = MotorDriverOptions::fromYaml(xmlRpcToYaml(p["driver"]), "driver");
    } catch (const ConfigError& e) {
      r.add("driver", e.what());
    }
    if (r.ok() && o.poll_rate * o.driver.state_period < 2.0)
      r.add("poll_rate", "must be >= 2 / driver/state_period = " + std::to_string(2.0 / o.driver.state_period) + " Hz");
  }
  return o;
}

MotorDriverNode::MotorDriverNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh), t0_(Clock::now()) {}

MotorDriverNode::~MotorDriverNode() {
  if (!drv_) return;
  poll_timer_.stop();
  if (drv_->state() == DriverState::Shutdown) return;
  drv_->shutdown(now());
  ROS_INFO("motor_driver_node: shutdown: stop and disable sent, port closed");
}

double MotorDriverNode::now() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }

double MotorDriverNode::toDriverTime(const ros::Time& t) const {
  return now() - (ros::Time::now() - t).toSec();
}

ros::Time MotorDriverNode::toRosTime(double driver_time) const {
  const double ros_now = ros::Time::now().toSec();
  const double s = ros_now - (now() - driver_time);
  return s > 0 ? ros::Time(s) : ros::Time();
}

bool MotorDriverNode::init() {
  static_assert(static_cast<int>(DriverState::Shutdown) == 8, "MotorDriverState.msg constants follow the enum");
  const XmlRpc::XmlRpcValue params = ParamReader::fetch(pnh_);
  ParamReader reader(params, pnh_.getNamespace());
  opt_ = MotorDriverNodeOptions::load(reader, params);
  if (!parametersValid(reader, "motor_driver_node")) return false;
  // Replay interlock: a bag replay (use_sim_time) must never drive the hardware.
  bool sim_time = false;
  nh_.param("/use_sim_time", sim_time, false);
  if (sim_time || ros::Time::isSimTime()) {
    refused_sim_time_ = true;
    opt_.driver.refuse_to_open = true;
    ROS_ERROR("motor_driver_node: use_sim_time is true (bag replay?): REFUSING to open %s; nothing will be driven",
              opt_.driver.transport == "can" ? opt_.driver.can.interface.c_str() : opt_.driver.serial.port.c_str());
  }
  try {
    drv_ = std::make_unique<MotorDriver>(opt_.driver);
  } catch (const std::exception& e) {
    ROS_FATAL("motor_driver_node: %s", e.what());
    return false;
  }
  const int m = opt_.driver.motor_count, n = opt_.driver.imu_count;
  pos_ = vel_ = Eigen::VectorXd::Zero(m);
  joint_msg_.name.resize(m);
  for (int i = 0; i < m; ++i) joint_msg_.name[i] = "motor_" + std::to_string(i);
  joint_msg_.position.assign(m, 0.0);
  joint_msg_.velocity.assign(m, 0.0);
  imu_msgs_.resize(n);
  for (int k = 0; k < n; ++k) {
    imu_msgs_[k].header.frame_id = opt_.imu_frame_prefix + std::to_string(k);
    imu_msgs_[k].orientation_covariance[0] = -1;  // not provided (doc: sensor_msgs/Imu)
    imu_msgs_[k].linear_acceleration_covariance[0] = -1;
    imu_pubs_.push_back(nh_.advertise<sensor_msgs::Imu>("imu_" + std::to_string(k), 10));
  }
  joint_pub_ = nh_.advertise<sensor_msgs::JointState>("motor_states", 10);
  state_pub_ = nh_.advertise<MotorDriverState>("driver_state", 10, true);
  command_sub_ = nh_.subscribe("motor_command", 10, &MotorDriverNode::onCommand, this, ros::TransportHints().tcpNoDelay());
  controller_sub_ = nh_.subscribe("controller_state", 10, &MotorDriverNode::onControllerState, this,
                                  ros::TransportHints().tcpNoDelay());
  enable_srv_ = pnh_.advertiseService("enable", &MotorDriverNode::onEnable, this);
  disable_srv_ = pnh_.advertiseService("disable", &MotorDriverNode::onDisable, this);
  estop_srv_ = pnh_.advertiseService("estop", &MotorDriverNode::onEStop, this);
  reset_srv_ = pnh_.advertiseService("reset", &MotorDriverNode::onReset, this);
  updater_ = std::make_unique<diagnostic_updater::Updater>(nh_, pnh_);
  updater_->setHardwareID(opt_.driver.transport == "can" ? opt_.driver.can.interface : opt_.driver.serial.port);
  updater_->add("motor driver", this, &MotorDriverNode::diagnose);
  auto_enable_pending_ = opt_.auto_enable && !refused_sim_time_;
  std::string why;
  if (!setRealtimePriority(opt_.realtime_priority, why))
    ROS_WARN("motor_driver_node: realtime_priority %d not applied: %s", opt_.realtime_priority, why.c_str());
  std::signal(SIGINT, onStopSignal);  // replaces ROS's handler: the poll loop stops the motors, then shuts ROS down
  std::signal(SIGTERM, onStopSignal);
  drv_->start(now());
  poll_timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / opt_.poll_rate), &MotorDriverNode::onPoll, this);
  ROS_INFO("motor_driver_node: %s %s, %d motors, %d IMUs, poll %.0f Hz%s", opt_.driver.transport.c_str(),
           opt_.driver.transport == "can" ? opt_.driver.can.interface.c_str() : opt_.driver.serial.port.c_str(), m, n,
           opt_.poll_rate, opt_.auto_enable ? ", auto_enable (simulation)" : "");
  publishState(true);
  return true;
}

void MotorDriverNode::onPoll(const ros::WallTimerEvent&) {
  const double t = now();
  if (g_stop_requested) {
    poll_timer_.stop();
    drv_->shutdown(t);
    ROS_INFO("motor_driver_node: signal: stop and disable sent, port closed");
    publishState(true);
    ros::shutdown();
    return;
  }
  drv_->poll(t);
  if (drv_->counters().states != last_states_) {
    last_states_ = drv_->counters().states;
    publishFrame();
  }
  if (auto_enable_pending_ && drv_->state() == DriverState::Hold) {
    auto_enable_pending_ = false;
    if (drv_->enable(t)) {
      enable_stamp_ = ros::Time::now();
      ROS_INFO("motor_driver_node: auto_enable: ENABLED at the first connection");
    }
  }
  if (drv_->reason() != last_reason_ || drv_->state() != last_state_) {
    if (drv_->reason() != last_reason_) reason_override_.clear();
    last_reason_ = drv_->reason();
    const bool bad = drv_->state() == DriverState::CommLost || drv_->state() == DriverState::Fault ||
                     drv_->state() == DriverState::EStop;
    if (drv_->state() != last_state_) {
      if (bad)
        ROS_WARN("motor_driver_node: %s (%s; last state frame %.1f ms ago) %s", driverStateName(drv_->state()),
                 driverReasonName(drv_->reason()), 1e3 * (t - drv_->lastStateTime()), drv_->lastError().c_str());
      else
        ROS_INFO("motor_driver_node: %s (%s)", driverStateName(drv_->state()), driverReasonName(drv_->reason()));
    }
    last_state_ = drv_->state();
  }
  publishState(false);
  updater_->update();
}

void MotorDriverNode::publishFrame() {
  const ros::Time stamp = toRosTime(drv_->lastStateTime());
  drv_->motorPositions(pos_);
  drv_->motorSpeeds(vel_);
  joint_msg_.header.stamp = stamp;
  for (int i = 0; i < pos_.size(); ++i) joint_msg_.position[i] = pos_[i], joint_msg_.velocity[i] = vel_[i];
  // IMUs first: the controller steps on motor_states and then finds the IMUs of the same frame.
  for (size_t k = 0; k < imu_msgs_.size(); ++k) {
    const ImuSample& s = drv_->imu(static_cast<int>(k));
    sensor_msgs::Imu& m = imu_msgs_[k];
    m.header.stamp = toRosTime(s.stamp);
    m.orientation.w = s.q.w(), m.orientation.x = s.q.x(), m.orientation.y = s.q.y(), m.orientation.z = s.q.z();
    m.angular_velocity.x = s.angular_velocity.x(), m.angular_velocity.y = s.angular_velocity.y(),
    m.angular_velocity.z = s.angular_velocity.z();
    imu_pubs_[k].publish(m);
  }
  joint_pub_.publish(joint_msg_);
}

void MotorDriverNode::publishState(bool force) {
  const ros::WallTime w = ros::WallTime::now();
  const uint8_t code = stateCode(drv_->state());
  if (!force && code == last_published_state_ && (w - last_state_pub_).toSec() < 1.0 / opt_.state_rate) return;
  last_published_state_ = code;
  last_state_pub_ = w;
  const DriverCounters& c = drv_->counters();
  MotorDriverState& s = state_msg_;
  s.header.stamp = ros::Time::now();
  s.state = code;
  s.state_name = driverStateName(drv_->state());
  s.reason = reason_override_.empty() ? driverReasonName(drv_->reason()) : reason_override_;
  if (refused_sim_time_) s.reason = "use_sim_time (replay interlock)";
  s.enable_stamp = enable_stamp_;
  s.state_fresh = drv_->stateFresh(now());
  s.motor_status_or = drv_->motorStatusOr();
  s.states = c.states, s.comm_lost = c.comm_lost, s.reconnects = c.reconnects, s.commands_sent = c.commands_sent;
  s.commands_rejected = c.commands_rejected + commands_bad_, s.commands_saturated = c.commands_saturated;
  s.command_timeouts = c.command_timeouts, s.motor_faults = c.motor_faults, s.estops = c.estops;
  s.last_error = drv_->lastError();
  state_pub_.publish(s);
}

void MotorDriverNode::onCommand(const sensor_msgs::JointState::ConstPtr& msg) {
  if (static_cast<int>(msg->velocity.size()) != opt_.driver.motor_count) {
    ++commands_bad_;
    ROS_WARN_THROTTLE(1.0, "motor_driver_node: motor_command rejected: %zu velocities, expected %d",
                      msg->velocity.size(), opt_.driver.motor_count);
    return;
  }
  Eigen::Map<const Eigen::VectorXd> v(msg->velocity.data(), opt_.driver.motor_count);
  const double t = now();
  const CommandResult r = drv_->sendVelocities(v, toDriverTime(msg->header.stamp), t);
  if (r == CommandResult::NonFinite || r == CommandResult::Stale)
    ROS_WARN_THROTTLE(1.0, "motor_driver_node: motor_command %s", commandResultName(r));
}

void MotorDriverNode::onControllerState(const ControllerState::ConstPtr& msg) {
  // Judge only a controller that has reset for the current enable (an older latch is cleared by that reset).
  if (!msg->latched || drv_->state() != DriverState::Enabled || msg->reset_for_enable != enable_stamp_) return;
  drv_->disable(now());
  ++controller_disables_;
  reason_override_ = "controller_latched: " + msg->latched_cause;
  last_reason_ = drv_->reason();
  ROS_ERROR("motor_driver_node: the controller latched (%s, index %d): motors disabled; call ~enable to resume",
            msg->latched_cause.c_str(), msg->bad_index);
  publishState(true);
}

std::string MotorDriverNode::describe() const {
  return std::string(driverStateName(drv_->state())) + " (" +
         (reason_override_.empty() ? driverReasonName(drv_->reason()) : reason_override_) + ")";
}

bool MotorDriverNode::onEnable(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  if (refused_sim_time_) {
    res.success = false;
    res.message = "refused: use_sim_time is true (replay interlock)";
    return true;
  }
  res.success = drv_->enable(now());
  if (res.success) enable_stamp_ = ros::Time::now();
  res.message = res.success ? "ENABLED" : "not enabled: the driver is " + describe() + " (enable needs HOLD with fresh state)";
  publishState(true);
  return true;
}

bool MotorDriverNode::onDisable(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const bool was = drv_->state() == DriverState::Enabled;
  drv_->disable(now());
  res.success = was;
  res.message = describe();
  publishState(true);
  return true;
}

bool MotorDriverNode::onEStop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  drv_->estop(now());
  res.success = drv_->state() == DriverState::EStop || refused_sim_time_;
  res.message = describe();
  ROS_WARN("motor_driver_node: E-STOP latched (reset, then enable, to resume)");
  publishState(true);
  return true;
}

bool MotorDriverNode::onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  res.success = drv_->reset(now());
  res.message = res.success ? "reset: " + describe() + "; motion resumes only after ~enable"
                            : "nothing to reset: " + describe();
  publishState(true);
  return true;
}

void MotorDriverNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  using diagnostic_msgs::DiagnosticStatus;
  const MotorDriverState& s = state_msg_;
  const uint8_t st = s.state;
  const uint8_t level = st == MotorDriverState::ENABLED || st == MotorDriverState::HOLD ? DiagnosticStatus::OK
                        : st == MotorDriverState::CONNECTING || st == MotorDriverState::SHUTDOWN ? DiagnosticStatus::WARN
                                                                                        : DiagnosticStatus::ERROR;
  stat.summary(level, describe());
  stat.add("state", s.state_name);
  stat.add("reason", s.reason);
  stat.add("port", opt_.driver.transport == "can" ? opt_.driver.can.interface : opt_.driver.serial.port);
  stat.add("state frames", s.states);
  stat.add("comm lost", s.comm_lost);
  stat.add("reconnects", s.reconnects);
  stat.add("commands sent", s.commands_sent);
  stat.add("commands rejected", s.commands_rejected);
  stat.add("commands saturated", s.commands_saturated);
  stat.add("dead-man zeros", s.command_timeouts);
  stat.add("motor faults", s.motor_faults);
  stat.add("e-stops", s.estops);
  stat.add("controller disables", controller_disables_);
  stat.add("motor status OR", s.motor_status_or);
  stat.add("last error", s.last_error);
}

}  // namespace continuum_avoidance
