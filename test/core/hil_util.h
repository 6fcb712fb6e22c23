#pragma once
/// \file hil_util.h
/// \brief Test helpers for the controller and the device simulator: a byte-level plant (the simulator driven by
/// encoded frames, no OS transport), conversions from device states to controller inputs, attitude errors.

#include <gtest/gtest.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <Eigen/Core>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "continuum_avoidance/core/attitude_controller.h"
#include "continuum_avoidance/core/device_sim.h"
#include "continuum_avoidance/core/motor_protocol.h"

namespace continuum_avoidance {
namespace test {

/// \brief Bytes waiting to be read on `fd` (0 on error or for fd < 0).
inline size_t bytesAvailable(int fd) {
  int avail = 0;
  if (fd < 0 || ioctl(fd, FIONREAD, &avail) != 0 || avail < 0) return 0;
  return static_cast<size_t>(avail);
}

/// \brief Waits until `fd` has at least `n` bytes to read (at most 0.5 s): the lock step of the pty tests.
inline void waitBytes(int fd, size_t n) {
  if (fd < 0 || n == 0) return;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
  for (;;) {
    int avail = 0;
    if (ioctl(fd, FIONREAD, &avail) != 0 || static_cast<size_t>(avail) >= n) return;
    if (std::chrono::steady_clock::now() > until) return;
    std::this_thread::sleep_for(std::chrono::microseconds(20));
  }
}

/// \brief A fresh symlink path for a test pty.
inline std::string uniqueLink() {
  static int n = 0;
  return "/tmp/cr_hil_" + std::to_string(getpid()) + "_" + std::to_string(n++);
}

/// \brief Motor positions [rad] and speeds [rad/s] and IMU samples (stamped `now`) from a device state.
inline void fromDeviceState(const protocol::DeviceState& st, double counts_per_rev, double now, Eigen::VectorXd& pos,
                            Eigen::VectorXd& speed, std::vector<ImuSample>& imus) {
  pos.resize(st.motor_count);
  speed.resize(st.motor_count);
  for (int i = 0; i < st.motor_count; ++i) {
    pos[i] = st.motors[i].encoder * 2 * M_PI / counts_per_rev;
    speed[i] = st.motors[i].speed;
  }
  imus.resize(st.imu_count);
  for (int k = 0; k < st.imu_count; ++k) {
    const protocol::ImuRecord& r = st.imus[k];
    imus[k].q = Eigen::Quaterniond(r.qw, r.qx, r.qy, r.qz);
    imus[k].angular_velocity = Eigen::Vector3d(r.wx, r.wy, r.wz);
    imus[k].stamp = now;
  }
}

/// \brief The device simulator driven directly with encoded frames (no pty): the protocol without the OS.
class BytePlant {
 public:
  BytePlant(const RobotModel& model, const DeviceSimOptions& opt) : sim(model, opt) {}
  /// \brief Sends one command frame to the device at time t.
  void send(protocol::MsgType type, double t, const Eigen::VectorXd* v = nullptr) {
    protocol::HostCommand c;
    c.type = type;
    c.seq = ++seq_;
    if (v) {
      c.count = static_cast<int>(v->size());
      for (int i = 0; i < c.count; ++i) c.velocity[i] = (*v)[i];
    }
    uint8_t buf[protocol::kMaxFrame];
    size_t len = 0;
    ASSERT_EQ(protocol::encodeCommand(c, buf, sizeof buf, len), protocol::EncodeStatus::Ok);
    sim.receive(buf, len, t);
  }
  /// \brief Advances to t and decodes the newest state frame produced (false if none).
  bool advance(double t, protocol::DeviceState& st) {
    sim.advance(t);
    sim.takeOutput(t, bytes_);
    parser_.push(bytes_.data(), bytes_.size());
    protocol::Frame f;
    bool got = false;
    while (parser_.next(f))
      if (f.type == protocol::MsgType::State && protocol::decodeState(f.payload, f.length, st)) got = true;
    return got;
  }
  DeviceSimulator sim;

 private:
  uint8_t seq_ = 0;
  std::vector<uint8_t> bytes_;
  protocol::FrameParser parser_;
};

/// \brief Largest attitude error [rad] between the end disks of configurations q and q_ref (relative attitudes).
inline double maxSegmentAttitudeError(const RobotModel& m, const Eigen::VectorXd& q, const Eigen::VectorXd& q_ref) {
  double worst = 0.0;
  for (int k = 0; k < m.numSegments(); ++k) {
    Frame a, b;
    const double L = m.segment(k).length;
    segmentLocalFrame(L, 1.0, q[2 * k] * std::cos(q[2 * k + 1]), q[2 * k] * std::sin(q[2 * k + 1]), a, nullptr, nullptr);
    segmentLocalFrame(L, 1.0, q_ref[2 * k] * std::cos(q_ref[2 * k + 1]), q_ref[2 * k] * std::sin(q_ref[2 * k + 1]), b,
                      nullptr, nullptr);
    worst = std::max(worst, quaternionError(Eigen::Quaterniond(b.R), Eigen::Quaterniond(a.R)).norm());
  }
  return worst;
}

}  // namespace test
}  // namespace continuum_avoidance
