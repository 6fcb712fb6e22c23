#include "continuum_avoidance/core/motor_driver.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

#include "continuum_avoidance/core/yaml_util.h"

namespace continuum_avoidance {

using protocol::MsgType;

const char* driverStateName(DriverState s) {
  switch (s) {
    case DriverState::Idle: return "IDLE";
    case DriverState::Refused: return "REFUSED";
    case DriverState::Connecting: return "CONNECTING";
    case DriverState::Hold: return "HOLD";
    case DriverState::Enabled: return "ENABLED";
    case DriverState::CommLost: return "COMM_LOST";
    case DriverState::Fault: return "FAULT";
    case DriverState::EStop: return "ESTOP";
    case DriverState::Shutdown: return "SHUTDOWN";
  }
  return "UNKNOWN";
}

const char* driverReasonName(DriverReason r) {
  switch (r) {
    case DriverReason::None: return "none";
    case DriverReason::NotStarted: return "not started";
    case DriverReason::ReplayInterlock: return "replay interlock (use_sim_time): the port is never opened";
    case DriverReason::OpenFailed: return "could not open the port";
    case DriverReason::WaitingForState: return "port open, waiting for the first state frame";
    case DriverReason::StateTimeout: return "no state frame for comm_lost_periods periods";
    case DriverReason::LinkError: return "transport error";
    case DriverReason::BadDeviceState: return "device reports a different motor or IMU count";
    case DriverReason::Reconnected: return "link back: holding until enable";
    case DriverReason::EnableRequested: return "enabled";
    case DriverReason::DisableRequested: return "disabled";
    case DriverReason::MotorError: return "motor error bit: all tendons stopped";
    case DriverReason::DeviceDisabled: return "the device disabled itself (watchdog?)";
    case DriverReason::EStopRequested: return "e-stop latched";
    case DriverReason::ResetDone: return "reset: holding until enable";
    case DriverReason::ShutdownRequested: return "shut down";
  }
  return "unknown";
}

const char* commandResultName(CommandResult r) {
  switch (r) {
    case CommandResult::Sent: return "sent";
    case CommandResult::NotEnabled: return "rejected: not enabled";
    case CommandResult::Stale: return "rejected: stamped before the last enable";
    case CommandResult::NonFinite: return "rejected: non-finite velocity (zeros sent)";
    case CommandResult::BadSize: return "rejected: wrong motor count";
    case CommandResult::LinkFailed: return "link failed";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------------------------------
void MotorDriverOptions::validate(ProblemList& pr) const {
  if (transport != "serial" && transport != "can")
    pr.add("transport", "must be 'serial' or 'can' (got '" + transport + "')");
  if (transport == "serial") {
    if (serial.port.empty()) pr.add("serial.port", "must not be empty");
    if (!isSupportedBaud(serial.baud)) pr.add("serial.baud", "unsupported baud rate " + std::to_string(serial.baud));
  }
  if (transport == "can" && can.interface.empty()) pr.add("can.interface", "must not be empty");
  if (motor_count < 1 || motor_count > protocol::kMaxMotors)
    pr.add("motor_count", "must be in [1, " + std::to_string(protocol::kMaxMotors) + "]");
  if (imu_count < 0 || imu_count > protocol::kMaxImus)
    pr.add("imu_count", "must be in [0, " + std::to_string(protocol::kMaxImus) + "]");
  auto pos = [&](double v, const char* key, const char* unit) {
    if (!std::isfinite(v) || v <= 0) pr.add(key, std::string("must be > 0 ") + unit + " (got " + std::to_string(v) + ")");
  };
  pos(counts_per_rev, "counts_per_rev", "counts");
  pos(state_period, "state_period", "s");
  pos(command_timeout, "command_timeout", "s");
  pos(max_speed, "max_speed", "rad/s");
  pos(connect_timeout, "connect_timeout", "s");
  pos(heartbeat_period, "heartbeat_period", "s");
  pos(reconnect_initial, "reconnect_initial", "s");
  pos(reconnect_max, "reconnect_max", "s");
  if (comm_lost_periods < 1) pr.add("comm_lost_periods", "must be >= 1");
  if (std::isfinite(reconnect_initial) && std::isfinite(reconnect_max) && reconnect_max < reconnect_initial)
    pr.add("reconnect_max", "must be >= reconnect_initial");
  // The device watchdog is 100 ms: the host must talk to it more often than that.
  if (std::isfinite(heartbeat_period) && heartbeat_period >= 0.1)
    pr.add("heartbeat_period", "must be < 0.1 s (the device watchdog period)");
}

MotorDriverOptions MotorDriverOptions::fromYaml(const YAML::Node& n, const std::string& source) {
  ProblemList pr;
  MotorDriverOptions o;
  yaml_util::checkKnownKeys(n,
                            {"transport", "serial", "can", "motor_count", "imu_count", "counts_per_rev", "state_period",
                             "comm_lost_periods", "command_timeout", "max_speed", "connect_timeout",
                             "heartbeat_period", "reconnect_initial", "reconnect_max", "refuse_to_open"},
                            "", pr);
  if (auto v = yaml_util::getString(n, "transport", "", pr)) o.transport = *v;
  if (o.transport == "serial") {
    const YAML::Node s = n["serial"];
    yaml_util::checkKnownKeys(s, {"port", "baud"}, "serial", pr);
    if (auto v = yaml_util::getString(s, "port", "serial", pr)) o.serial.port = *v;
    if (auto v = yaml_util::getInt(s, "baud", "serial", pr)) o.serial.baud = static_cast<int>(*v);
  } else if (o.transport == "can") {
    const YAML::Node c = n["can"];
    yaml_util::checkKnownKeys(c, {"interface"}, "can", pr);
    if (auto v = yaml_util::getString(c, "interface", "can", pr)) o.can.interface = *v;
  }
  if (auto v = yaml_util::getInt(n, "motor_count", "", pr)) o.motor_count = static_cast<int>(*v);
  if (auto v = yaml_util::getInt(n, "imu_count", "", pr)) o.imu_count = static_cast<int>(*v);
  if (auto v = yaml_util::getDouble(n, "counts_per_rev", "", pr)) o.counts_per_rev = *v;
  if (auto v = yaml_util::getDouble(n, "state_period", "", pr)) o.state_period = *v;
  if (auto v = yaml_util::getInt(n, "comm_lost_periods", "", pr)) o.comm_lost_periods = static_cast<int>(*v);
  if (auto v = yaml_util::getDouble(n, "command_timeout", "", pr)) o.command_timeout = *v;
  if (auto v = yaml_util::getDouble(n, "max_speed", "", pr)) o.max_speed = *v;
  if (auto v = yaml_util::getDouble(n, "connect_timeout", "", pr)) o.connect_timeout = *v;
  if (auto v = yaml_util::getDouble(n, "heartbeat_period", "", pr)) o.heartbeat_period = *v;
  if (auto v = yaml_util::getDouble(n, "reconnect_initial", "", pr)) o.reconnect_initial = *v;
  if (auto v = yaml_util::getDouble(n, "reconnect_max", "", pr)) o.reconnect_max = *v;
  if (auto v = yaml_util::getBool(n, "refuse_to_open", "", pr, false)) o.refuse_to_open = *v;
  if (pr.empty()) o.validate(pr);
  pr.throwIfAny(source);
  return o;
}

MotorDriverOptions MotorDriverOptions::fromYamlFile(const std::string& path) {
  return fromYaml(yaml_util::loadFile(path), path);
}

// ---------------------------------------------------------------------------------------------------------------
// Driver
// ---------------------------------------------------------------------------------------------------------------
namespace {
/// Signed distance between two 8-bit sequence numbers (a - b), modulo 256.
int seqDiff(uint8_t a, uint8_t b) { return static_cast<int8_t>(static_cast<uint8_t>(a - b)); }
}  // namespace

MotorDriver::MotorDriver(const MotorDriverOptions& options, std::unique_ptr<MotorLink> link)
    : opt_(options), link_(std::move(link)) {
  ProblemList pr;
  opt_.validate(pr);
  pr.throwIfAny("motor driver options");
  if (!link_) {
    if (opt_.transport == "can")
      link_ = std::make_unique<CanLink>(opt_.can);
    else
      link_ = std::make_unique<SerialLink>(opt_.serial);
  }
  imu_.assign(opt_.imu_count, ImuSample());
  imu_counter_.assign(opt_.imu_count, 0);
  last_sent_ = Eigen::VectorXd::Zero(opt_.motor_count);
  backoff_ = opt_.reconnect_initial;
}

MotorDriver::~MotorDriver() {
  if (started_ && !shut_down_) shutdown(last_tx_ > -1e299 ? last_tx_ : 0.0);
}

void MotorDriver::updateState() {
  if (shut_down_) state_ = DriverState::Shutdown;
  else if (estop_latched_) state_ = DriverState::EStop;  // in every state, even before start() or when refused
  else if (!started_) state_ = DriverState::Idle;
  else if (refused_) state_ = DriverState::Refused;
  else if (fault_latched_) state_ = DriverState::Fault;
  else if (conn_ != Conn::Up) state_ = (conn_ == Conn::Waiting && !ever_connected_ && counters_.comm_lost == 0)
                                          ? DriverState::Connecting
                                          : DriverState::CommLost;
  else state_ = enabled_ ? DriverState::Enabled : DriverState::Hold;
}

bool MotorDriver::stateFresh(double now) const {
  return has_state_ && conn_ == Conn::Up &&
         now - last_state_time_ < (opt_.comm_lost_periods - 0.25) * opt_.state_period;
}

bool MotorDriver::sendCmd(MsgType type, double now) {
  if (!link_->isOpen()) return false;
  cmd_.type = type;
  cmd_.seq = ++seq_;
  if (type == MsgType::Velocity) {
    cmd_.count = opt_.motor_count;
    for (int i = 0; i < opt_.motor_count; ++i) cmd_.velocity[i] = last_sent_[i];
  } else {
    cmd_.count = 0;
  }
  const LinkStatus st = link_->send(cmd_);
  last_tx_ = now;
  if (st == LinkStatus::Lost) {
    last_error_ = link_->lastError();
    loseComm(now, DriverReason::LinkError);
    return false;
  }
  return st == LinkStatus::Ok;
}

void MotorDriver::stopMotors(double now, bool disable) {
  last_sent_.setZero();
  zero_sent_ = true;
  if (!link_->isOpen()) return;
  sendCmd(MsgType::Velocity, now);
  if (disable && link_->isOpen()) sendCmd(MsgType::Disable, now);
}

void MotorDriver::loseComm(double now, DriverReason r) {
  const bool was_open = link_->isOpen();
  enabled_ = false;
  pending_enable_ = false;
  if (conn_ != Conn::Closed || was_open) ++counters_.comm_lost;
  conn_ = Conn::Closed;  // set before stopMotors so that a send failure cannot recurse
  if (was_open) {
    last_sent_.setZero();
    cmd_.type = MsgType::Velocity;  // best effort: a zero command and a disable, then close
    cmd_.count = opt_.motor_count;
    cmd_.velocity.fill(0.0);
    cmd_.seq = ++seq_;
    if (link_->send(cmd_) == LinkStatus::Ok) {
      cmd_.type = MsgType::Disable;
      cmd_.count = 0;
      cmd_.seq = ++seq_;
      link_->send(cmd_);
    }
    if (!link_->lastError().empty()) last_error_ = link_->lastError();
    link_->close();
  }
  next_reconnect_ = now + backoff_;
  backoff_ = std::min(2.0 * backoff_, opt_.reconnect_max);
  reason_ = r;
  updateState();
}

void MotorDriver::tryOpen(double now) {
  ++counters_.reconnect_attempts;
  const LinkStatus st = link_->open();
  if (st != LinkStatus::Ok) {
    last_error_ = link_->lastError();
    reason_ = DriverReason::OpenFailed;
    next_reconnect_ = now + backoff_;
    backoff_ = std::min(2.0 * backoff_, opt_.reconnect_max);
    updateState();
    return;
  }
  conn_ = Conn::Waiting;
  open_time_ = now;
  reason_ = DriverReason::WaitingForState;
  // The first frame on a new link: e-stop if latched, otherwise a disable (never resume what the device had).
  sendCmd(estop_latched_ ? MsgType::EStop : MsgType::Disable, now);
  updateState();
}

void MotorDriver::start(double now) {
  if (started_) return;
  started_ = true;
  if (opt_.refuse_to_open) {
    refused_ = true;
    reason_ = DriverReason::ReplayInterlock;
    updateState();
    return;
  }
  tryOpen(now);
}

void MotorDriver::onState(double now) {
  if (dev_.motor_count != opt_.motor_count || dev_.imu_count != opt_.imu_count) {
    has_state_ = false;
    loseComm(now, DriverReason::BadDeviceState);
    return;
  }
  ++counters_.states;
  has_state_ = true;
  last_state_time_ = now;
  if (conn_ != Conn::Up) {
    if (ever_connected_ || counters_.comm_lost > 0) {
      ++counters_.reconnects;
      reason_ = DriverReason::Reconnected;
    } else {
      reason_ = DriverReason::None;
    }
    conn_ = Conn::Up;
    ever_connected_ = true;
    enabled_ = false;
    backoff_ = opt_.reconnect_initial;
  }
  for (int k = 0; k < opt_.imu_count; ++k) {
    const protocol::ImuRecord& r = dev_.imus[k];
    if (!(r.flags & protocol::kImuValid)) continue;
    if (imu_[k].stamp < 0 || r.counter != imu_counter_[k]) {
      imu_counter_[k] = r.counter;
      imu_[k].q = Eigen::Quaterniond(r.qw, r.qx, r.qy, r.qz);
      imu_[k].angular_velocity = Eigen::Vector3d(r.wx, r.wy, r.wz);
      imu_[k].stamp = now;
    }
  }
  // Frames the device sent before it processed our reset still show the old latches: ignore them until it echoes.
  if (pending_reset_ && seqDiff(dev_.echo_seq, reset_seq_) >= 0) pending_reset_ = false;
  if (!pending_reset_) {
    const bool motor_error = (motorStatusOr() & protocol::kMotorErrorMask) || (dev_.flags & protocol::kDevFault);
    if (motor_error && !fault_latched_) {
      fault_latched_ = true;
      ++counters_.motor_faults;
      enabled_ = false;
      reason_ = DriverReason::MotorError;
      stopMotors(now, true);  // every tendon together: they pull against each other
    }
    if ((dev_.flags & protocol::kDevEStopLatched) && !estop_latched_) {
      estop_latched_ = true;  // the device's own e-stop (button) latches here too
      ++counters_.estops;
      enabled_ = false;
      reason_ = DriverReason::EStopRequested;
    }
  }
  if (pending_enable_ && seqDiff(dev_.echo_seq, enable_seq_) >= 0) pending_enable_ = false;
  if (enabled_ && !pending_enable_ && !(dev_.flags & protocol::kDevEnabled)) {
    enabled_ = false;
    reason_ = DriverReason::DeviceDisabled;
    stopMotors(now, true);
  }
}

DriverState MotorDriver::poll(double now) {
  if (!started_ || refused_ || shut_down_) return state_;
  if (!link_->isOpen()) {
    if (conn_ != Conn::Closed) loseComm(now, DriverReason::LinkError);
    if (now >= next_reconnect_) tryOpen(now);
    if (!link_->isOpen()) return state_;
  }
  int n = 0;
  protocol::DeviceState incoming;
  const LinkStatus st = link_->receive(incoming, n);
  if (st == LinkStatus::Lost) {
    last_error_ = link_->lastError();
    loseComm(now, DriverReason::LinkError);
    return state_;
  }
  if (n > 0) {
    dev_ = incoming;
    onState(now);
    if (!link_->isOpen()) return state_;
  }
  // Timeouts.
  if (conn_ == Conn::Waiting && now - open_time_ >= opt_.connect_timeout) {
    loseComm(now, DriverReason::StateTimeout);
    return state_;
  }
  if (conn_ == Conn::Up && !stateFresh(now)) {
    loseComm(now, DriverReason::StateTimeout);
    return state_;
  }
  // Keep-alive traffic.
  if (estop_latched_) {
    if (now - last_tx_ >= opt_.heartbeat_period) sendCmd(MsgType::EStop, now);
  } else if (enabled_) {
    if (!zero_sent_ && now - last_command_ > opt_.command_timeout) {
      ++counters_.command_timeouts;
      stopMotors(now, false);  // host-side dead-man: zeros, stay enabled (a new command may follow)
    } else if (zero_sent_ && now - last_tx_ >= opt_.heartbeat_period) {
      sendCmd(MsgType::Velocity, now);  // zeros again: keeps the device watchdog alive
    }
  } else if (now - last_tx_ >= opt_.heartbeat_period) {
    sendCmd(MsgType::Heartbeat, now);
  }
  updateState();
  return state_;
}

CommandResult MotorDriver::sendVelocities(const Eigen::Ref<const Eigen::VectorXd>& v, double stamp, double now) {
  if (state_ != DriverState::Enabled) {
    ++counters_.commands_rejected;
    return CommandResult::NotEnabled;
  }
  if (v.size() != opt_.motor_count) {
    ++counters_.commands_rejected;
    return CommandResult::BadSize;
  }
  if (!(stamp >= enable_time_)) {  // also rejects a NaN stamp
    ++counters_.commands_rejected;
    return CommandResult::Stale;
  }
  if (!v.allFinite()) {
    ++counters_.commands_rejected;
    stopMotors(now, false);
    last_command_ = now;
    return CommandResult::NonFinite;
  }
  bool saturated = false;
  for (int i = 0; i < opt_.motor_count; ++i) {
    const double c = std::max(-opt_.max_speed, std::min(opt_.max_speed, v[i]));
    saturated |= c != v[i];
    last_sent_[i] = c;
  }
  if (saturated) ++counters_.commands_saturated;
  zero_sent_ = last_sent_.isZero(0.0);
  last_command_ = now;
  if (!sendCmd(MsgType::Velocity, now)) {
    if (!link_->isOpen()) return CommandResult::LinkFailed;
  }
  ++counters_.commands_sent;
  return CommandResult::Sent;
}

bool MotorDriver::enable(double now) {
  updateState();
  if (state_ != DriverState::Hold || !stateFresh(now) || pending_reset_) return false;
  if ((motorStatusOr() & protocol::kMotorErrorMask) || (dev_.flags & (protocol::kDevFault | protocol::kDevEStopLatched)))
    return false;
  last_sent_.setZero();
  if (!sendCmd(MsgType::Enable, now)) return false;
  enable_seq_ = seq_;
  pending_enable_ = true;
  enabled_ = true;
  enable_time_ = now;
  last_command_ = now;
  zero_sent_ = true;
  sendCmd(MsgType::Velocity, now);  // zeros until the controller's first fresh command
  reason_ = DriverReason::EnableRequested;
  updateState();
  return state_ == DriverState::Enabled;
}

void MotorDriver::disable(double now) {
  if (enabled_) {
    enabled_ = false;
    reason_ = DriverReason::DisableRequested;
    stopMotors(now, true);
  }
  updateState();
}

void MotorDriver::estop(double now) {
  if (!estop_latched_) ++counters_.estops;
  estop_latched_ = true;
  enabled_ = false;
  pending_enable_ = false;
  last_sent_.setZero();
  zero_sent_ = true;
  if (link_->isOpen()) sendCmd(MsgType::EStop, now);
  reason_ = DriverReason::EStopRequested;
  updateState();
}

bool MotorDriver::reset(double now) {
  if (!estop_latched_ && !fault_latched_) return false;
  estop_latched_ = false;
  fault_latched_ = false;
  enabled_ = false;
  if (link_->isOpen()) {
    sendCmd(MsgType::ClearFaults, now);
    reset_seq_ = seq_;
    pending_reset_ = true;
  }
  reason_ = DriverReason::ResetDone;
  updateState();
  return true;
}

void MotorDriver::shutdown(double now) {
  if (shut_down_) return;
  enabled_ = false;
  if (link_->isOpen()) {
    stopMotors(now, true);
    link_->close();
  }
  conn_ = Conn::Closed;
  shut_down_ = true;
  reason_ = DriverReason::ShutdownRequested;
  updateState();
}

void MotorDriver::motorPositions(Eigen::Ref<Eigen::VectorXd> out) const {
  const double k = 2.0 * M_PI / opt_.counts_per_rev;
  for (int i = 0; i < opt_.motor_count; ++i) out[i] = dev_.motors[i].encoder * k;
}

void MotorDriver::motorSpeeds(Eigen::Ref<Eigen::VectorXd> out) const {
  for (int i = 0; i < opt_.motor_count; ++i) out[i] = dev_.motors[i].speed;
}

uint16_t MotorDriver::motorStatusOr() const {
  uint16_t s = 0;
  for (int i = 0; i < dev_.motor_count && i < protocol::kMaxMotors; ++i) s |= dev_.motors[i].status;
  return s;
}

}  // namespace continuum_avoidance
