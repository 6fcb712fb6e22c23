#include "continuum_avoidance/core/device_sim.h"

#include <errno.h>
#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace continuum_avoidance {

using protocol::MsgType;

DeviceSimulator::DeviceSimulator(const RobotModel& model, const DeviceSimOptions& options)
    : model_(model),
      opt_(options),
      tendons_(model),
      kin_(model),
      m_(model.numTendons()),
      n_(model.numSegments()),
      rng_(options.seed) {
  if (m_ > protocol::kMaxMotors || n_ > protocol::kMaxImus)
    throw std::invalid_argument("device simulator: more motors or IMUs than the protocol carries");
  cmd_ = target_ = speed_ = angle_ = dl_ = excess_ = Eigen::VectorXd::Zero(m_);
  q_ = uv_ = uvdot_ = Eigen::VectorXd::Zero(2 * n_);
  latched_error_.assign(m_, 0);
  imu_state_.imu_count = n_;
  updateImus(0.0);
}

void DeviceSimulator::setConfiguration(const Eigen::VectorXd& q) {
  tendons_.jointToActuator(q, dl_);
  angle_ = -dl_ / opt_.spool_radius;
  speed_.setZero();
  physics(0.0);
}

uint16_t DeviceSimulator::motorStatus(int i) const {
  uint16_t s = latched_error_[i] | faults.motor_error[i];
  if (excess_[i] > opt_.slack_tolerance) s |= protocol::kMotorTendonSlack;
  if (std::abs(cmd_[i]) > opt_.max_motor_speed) s |= protocol::kMotorSpeedLimit;
  return s;
}

void DeviceSimulator::handle(const protocol::HostCommand& c, double now) {
  ++frames_rx_;
  echo_seq_ = c.seq;
  last_rx_ = now;  // any valid host frame keeps the watchdog alive
  last_cmd_ = c;
  switch (c.type) {
    case MsgType::Velocity:
      if (enabled_ && c.count == m_) {
        bool nonzero = false;
        for (int i = 0; i < m_; ++i) {
          cmd_[i] = c.velocity[i];
          nonzero |= c.velocity[i] != 0.0;
        }
        if (nonzero) ++nonzero_commands_, last_nonzero_time_ = now;
      }
      if (opt_.reply_to_commands) reply_due_ = true;
      break;
    case MsgType::Enable: {
      bool err = false;
      for (int i = 0; i < m_; ++i) err |= (motorStatus(i) & protocol::kMotorErrorMask) != 0;
      if (!estop_ && !err) {
        enabled_ = true;
        watchdog_tripped_ = false;
        cmd_.setZero();  // never resume an old command
      }
      break;
    }
    case MsgType::Disable:
      enabled_ = false;
      cmd_.setZero();
      break;
    case MsgType::EStop:
      estop_ = true;
      enabled_ = false;
      cmd_.setZero();
      break;
    case MsgType::Heartbeat:
      break;
    case MsgType::ClearFaults:
      estop_ = false;
      watchdog_tripped_ = false;
      for (int i = 0; i < m_; ++i) latched_error_[i] = faults.motor_error[i];  // active faults stay
      break;
    case MsgType::State:
      break;
  }
  if (!enabled_) target_.setZero();  // a stop takes effect at once, not at the next physics step
}

void DeviceSimulator::receive(const uint8_t* data, size_t n, double now) {
  if (faults.silent) return;
  size_t off = 0;
  while (off < n) {
    off += parser_.push(data + off, n - off);
    protocol::Frame f;
    while (parser_.next(f)) {
      protocol::HostCommand c;
      if (protocol::decodeCommand(f.type, f.seq, f.payload, f.length, c)) handle(c, now);
    }
  }
}

void DeviceSimulator::physics(double h) {
  bool any_error = false;
  for (int i = 0; i < m_; ++i) {
    latched_error_[i] |= faults.motor_error[i];
    any_error |= latched_error_[i] != 0;
  }
  if (any_error) {
    enabled_ = false;  // the firmware stops every motor together on any motor error
    cmd_.setZero();
  }
  const double a = h > 0 ? 1.0 - std::exp(-h / opt_.motor_time_constant) : 0.0;
  for (int i = 0; i < m_; ++i) {
    target_[i] = enabled_ ? std::max(-opt_.max_motor_speed, std::min(opt_.max_motor_speed, cmd_[i])) : 0.0;
    const double w0 = speed_[i];
    speed_[i] += a * (target_[i] - speed_[i]);
    angle_[i] += 0.5 * (w0 + speed_[i]) * h;
  }
  dl_ = -opt_.spool_radius * angle_;
  tendons_.actuatorToJoint(dl_, q_);
  // Path lengths of the fitted configuration; the excess is slack (> 0) or stretch (< 0).
  Eigen::VectorXd path(m_);
  tendons_.jointToActuator(q_, path);
  excess_ = dl_ - path;
  // (u, v) rates: the inverse map is linear in delta_l, so uvdot is the inverse map of the tendon rates.
  Eigen::VectorXd qdot(2 * n_), ldot = -opt_.spool_radius * speed_;
  tendons_.actuatorToJoint(ldot, qdot);
  thetaPhiToUV(qdot, uvdot_);
}

void DeviceSimulator::updateImus(double now) {
  forwardKinematics(model_, kin_, q_, true);
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::Vector3d w_world = Eigen::Vector3d::Zero();
  for (int k = 0; k < n_; ++k) {
    const SegmentState& s = kin_.seg[k];
    w_world += s.w[0] * uvdot_[2 * k] + s.w[1] * uvdot_[2 * k + 1];
    if (faults.silent_imu_mask & (1u << k)) continue;
    protocol::ImuRecord& r = imu_state_.imus[k];
    Eigen::Vector3d dn = opt_.imu_orientation_bias;
    if (opt_.imu_orientation_noise > 0) dn += opt_.imu_orientation_noise * Eigen::Vector3d(N(rng_), N(rng_), N(rng_));
    const double an = dn.norm();
    const Eigen::Quaterniond dq = an > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(an, dn / an)) : Eigen::Quaterniond::Identity();
    Eigen::Quaterniond q = dq * Eigen::Quaterniond(s.end.R);
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    Eigen::Vector3d w = s.end.R.transpose() * w_world + opt_.imu_rate_bias;
    if (opt_.imu_rate_noise > 0) w += opt_.imu_rate_noise * Eigen::Vector3d(N(rng_), N(rng_), N(rng_));
    r.qw = q.w(), r.qx = q.x(), r.qy = q.y(), r.qz = q.z();
    r.wx = w.x(), r.wy = w.y(), r.wz = w.z();
    r.flags = protocol::kImuValid;
    ++r.counter;
  }
  last_imu_ = now;
}

void DeviceSimulator::queueState(double now) {
  protocol::DeviceState st = imu_state_;
  st.device_time_us = static_cast<uint32_t>(static_cast<uint64_t>(now * 1e6));
  st.echo_seq = echo_seq_;
  st.motor_count = m_;
  st.imu_count = n_;
  bool err = false;
  for (int i = 0; i < m_; ++i) {
    st.motors[i].encoder = static_cast<int32_t>(std::llround(angle_[i] * opt_.counts_per_rev / (2 * M_PI)));
    st.motors[i].speed = speed_[i];
    st.motors[i].status = motorStatus(i);
    err |= (st.motors[i].status & protocol::kMotorErrorMask) != 0;
  }
  st.flags = (enabled_ ? protocol::kDevEnabled : 0) | (estop_ ? protocol::kDevEStopLatched : 0) |
             (watchdog_tripped_ ? protocol::kDevWatchdogTripped : 0) | (err ? protocol::kDevFault : 0);
  std::vector<uint8_t> buf(protocol::kMaxFrame);
  size_t len = 0;
  protocol::encodeState(st, ++tx_seq_, buf.data(), buf.size(), len);
  buf.resize(len);
  outq_.emplace_back(now + faults.reply_latency, std::move(buf));
  ++states_tx_;
  last_state_ = now;
}

void DeviceSimulator::advance(double now) {
  if (!started_) {
    started_ = true;
    t_ = now;
    last_rx_ = now;
  }
  while (t_ < now - 1e-12) {
    const double h = std::min(opt_.physics_step, now - t_);
    physics(h);
    t_ += h;
  }
  if (enabled_ && now - last_rx_ > opt_.watchdog_timeout) {
    enabled_ = false;
    watchdog_tripped_ = true;
    cmd_.setZero();
    physics(0.0);
  }
  updateImus(now);
  if (faults.silent) {
    reply_due_ = false;
    return;
  }
  if (reply_due_ || now - last_state_ >= opt_.state_period - 1e-6) queueState(now);
  reply_due_ = false;
}

size_t DeviceSimulator::takeOutput(double now, std::vector<uint8_t>& out) {
  out.clear();
  if (faults.silent) return 0;
  std::uniform_real_distribution<double> U(0.0, 1.0);
  if (faults.garbage_burst > 0) {
    for (size_t i = 0; i < faults.garbage_burst; ++i) out.push_back(static_cast<uint8_t>(rng_() & 0xFF));
    faults.garbage_burst = 0;
  }
  while (!outq_.empty() && outq_.front().first <= now + 1e-9) {
    for (uint8_t b : outq_.front().second) {
      if (faults.drop_byte_probability > 0 && U(rng_) < faults.drop_byte_probability) continue;
      if (faults.corrupt_byte_probability > 0 && U(rng_) < faults.corrupt_byte_probability)
        b ^= static_cast<uint8_t>(1u << (rng_() % 8));
      out.push_back(b);
    }
    outq_.pop_front();
  }
  return out.size();
}

// ---------------------------------------------------------------------------------------------------------------
// PtyDevice
// ---------------------------------------------------------------------------------------------------------------
PtyDevice::PtyDevice(DeviceSimulator& sim, const std::string& link_path) : sim_(sim), link_path_(link_path) {
  openPty();
}

PtyDevice::~PtyDevice() {
  hangup();
  if (!link_path_.empty()) ::unlink(link_path_.c_str());
}

void PtyDevice::openPty() {
  termios t{};
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  char name[256] = {0};
  if (openpty(&master_, &slave_, name, &t, nullptr) != 0)
    throw std::runtime_error(std::string("openpty failed: ") + std::strerror(errno));
  fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
  fcntl(master_, F_SETFD, FD_CLOEXEC);
  fcntl(slave_, F_SETFD, FD_CLOEXEC);
  slave_path_ = name;
  if (!link_path_.empty()) {
    const std::string tmp = link_path_ + ".tmp";
    ::unlink(tmp.c_str());
    if (::symlink(slave_path_.c_str(), tmp.c_str()) != 0 || ::rename(tmp.c_str(), link_path_.c_str()) != 0)
      throw std::runtime_error("cannot create the link " + link_path_ + ": " + std::strerror(errno));
  }
}

void PtyDevice::hangup() {
  // The simulator keeps the slave open while it runs so that the pty survives a host that closes and reopens the
  // port; closing both ends is what a pulled cable looks like to the host (read() returns EOF / EIO).
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
  master_ = slave_ = -1;
}

void PtyDevice::reopen() {
  hangup();
  openPty();
}

size_t PtyDevice::step(double now) {
  if (master_ < 0) {
    sim_.advance(now);
    sim_.takeOutput(now, out_);  // nobody listens: the bytes are lost
    return 0;
  }
  uint8_t buf[1024];
  for (;;) {
    const ssize_t r = ::read(master_, buf, sizeof buf);
    if (r <= 0) break;
    bytes_rx_ += static_cast<uint64_t>(r);
    sim_.receive(buf, static_cast<size_t>(r), now);
  }
  sim_.advance(now);
  sim_.takeOutput(now, out_);
  size_t written = 0;
  while (written < out_.size()) {
    const ssize_t w = ::write(master_, out_.data() + written, out_.size() - written);
    if (w <= 0) {
      dropped_full_ += out_.size() - written;  // the host does not read: the pty buffer is full
      break;
    }
    written += static_cast<size_t>(w);
  }
  bytes_tx_ += written;
  return written;
}

}  // namespace continuum_avoidance
