#pragma once
/// \file device_sim.h
/// \brief A simulator of the prototype's motor/IMU microcontroller speaking the serial protocol of
/// doc/motor_protocol.md, for hardware-in-the-loop tests over a real pseudo-terminal (no ROS).
///
/// Physics: every motor's speed follows its velocity command with a first-order lag (time constant tau), the spool
/// winds its tendon (delta_l = -r_spool * angle), the configuration is the inverse tendon map of the tendon lengths
/// (TendonMap::actuatorToJoint, least squares: a common-mode take-up changes no configuration, it tensions), the IMU
/// on each end disk reads the FK orientation and angular velocity with configurable noise and bias. The device
/// watchdog disables the motors if no host frame arrives for 100 ms. Fault knobs: reply latency, dropped and
/// corrupted bytes, garbage bursts, silence (a cut cable that does not hang up), hang-up, silent IMUs, motor errors.

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/motor_protocol.h"
#include "continuum_avoidance/core/robot_model.h"
#include "continuum_avoidance/core/tendon_map.h"

namespace continuum_avoidance {

/// \brief Simulator parameters (units in the comments; defaults match config/motor_driver.yaml and controller.yaml).
struct DeviceSimOptions {
  double motor_time_constant = 0.01;   ///< first-order speed response tau [s]
  double max_motor_speed = 60.0;       ///< device-side speed limit [rad/s]
  double counts_per_rev = 4096.0;      ///< encoder counts per spool revolution
  double spool_radius = 0.01;          ///< spool radius [m]
  double state_period = 0.002;         ///< period of unsolicited state frames [s]
  bool reply_to_commands = true;       ///< also send a state frame in reply to every velocity command
  double watchdog_timeout = 0.1;       ///< no host frame for this long while enabled: disable [s]
  double physics_step = 0.0005;        ///< integration sub-step [s]
  double imu_orientation_noise = 0.0;  ///< std of the orientation noise per axis [rad]
  double imu_rate_noise = 0.0;         ///< std of the gyro noise per axis [rad/s]
  Eigen::Vector3d imu_rate_bias = Eigen::Vector3d::Zero();         ///< gyro bias [rad/s] (IMU frame)
  Eigen::Vector3d imu_orientation_bias = Eigen::Vector3d::Zero();  ///< orientation bias, rotation vector [rad]
  double slack_tolerance = 0.0002;     ///< a tendon longer than its path by more than this reports slack [m]
  uint32_t seed = 1;                   ///< noise and fault random seed
};

/// \brief Fault knobs (may be changed between steps).
struct DeviceFaults {
  double reply_latency = 0.0;            ///< every outgoing frame is delayed by this [s]
  double drop_byte_probability = 0.0;    ///< each outgoing byte is dropped with this probability
  double corrupt_byte_probability = 0.0; ///< each outgoing byte gets a random bit flipped with this probability
  size_t garbage_burst = 0;              ///< random bytes written once before the next frame (then reset to 0)
  bool silent = false;                   ///< reads and writes nothing (a cut cable that does not hang up)
  uint32_t silent_imu_mask = 0;          ///< bit k: IMU k stops updating (its counter freezes)
  std::array<uint16_t, protocol::kMaxMotors> motor_error{};  ///< error bits forced on each motor (sticky)
};

/// \brief The device model, independent of the transport.
class DeviceSimulator {
 public:
  DeviceSimulator(const RobotModel& model, const DeviceSimOptions& options);

  /// \brief Consumes bytes received from the host at time `now` [s] (commands take effect at once).
  void receive(const uint8_t* data, size_t n, double now);
  /// \brief Integrates the physics up to `now` [s] and queues the state frames that are due.
  void advance(double now);
  /// \brief Moves the bytes due for transmission at `now` into `out`; returns their number.
  size_t takeOutput(double now, std::vector<uint8_t>& out);

  DeviceFaults faults;

  bool enabled() const { return enabled_; }
  bool estopLatched() const { return estop_; }
  bool watchdogTripped() const { return watchdog_tripped_; }
  /// \brief The velocity targets the motors follow now [rad/s] (zero when disabled).
  const Eigen::VectorXd& targets() const { return target_; }
  const Eigen::VectorXd& motorSpeeds() const { return speed_; }
  const Eigen::VectorXd& motorAngles() const { return angle_; }
  /// \brief True configuration [theta, phi, ...] [rad].
  const Eigen::VectorXd& configuration() const { return q_; }
  /// \brief Tendon length changes [m].
  const Eigen::VectorXd& tendonLengths() const { return dl_; }
  /// \brief Per tendon: length minus path length [m] (> 0: slack, < 0: stretched).
  const Eigen::VectorXd& tendonExcess() const { return excess_; }
  /// \brief Number of velocity frames with a non-zero target received while enabled.
  uint64_t nonzeroCommands() const { return nonzero_commands_; }
  /// \brief Time of the last non-zero velocity command accepted [s] (-inf if none).
  double lastNonzeroCommandTime() const { return last_nonzero_time_; }
  uint64_t framesReceived() const { return frames_rx_; }
  uint64_t badFramesReceived() const { return parser_.counters().bad_crc + parser_.counters().bad_length; }
  uint64_t statesSent() const { return states_tx_; }
  const protocol::HostCommand& lastCommand() const { return last_cmd_; }
  /// \brief Sets the true configuration (motor angles set consistently, speeds zero) — for test set-ups.
  void setConfiguration(const Eigen::VectorXd& q);

 private:
  void handle(const protocol::HostCommand& c, double now);
  void physics(double h);
  void updateImus(double now);
  void queueState(double now);
  uint16_t motorStatus(int i) const;

  const RobotModel& model_;
  DeviceSimOptions opt_;
  TendonMap tendons_;
  KinematicsData kin_;
  int m_, n_;
  protocol::FrameParser parser_;
  std::mt19937 rng_;
  double t_ = 0.0;
  bool started_ = false;
  bool enabled_ = false, estop_ = false, watchdog_tripped_ = false;
  double last_rx_ = 0.0, last_state_ = -1e300, last_imu_ = -1e300;
  bool reply_due_ = false;
  uint8_t echo_seq_ = 0, tx_seq_ = 0;
  Eigen::VectorXd cmd_, target_, speed_, angle_, dl_, q_, uv_, excess_, uvdot_;
  std::vector<uint16_t> latched_error_;
  protocol::DeviceState imu_state_;  ///< last IMU readings (with counters)
  std::deque<std::pair<double, std::vector<uint8_t>>> outq_;
  uint64_t nonzero_commands_ = 0, frames_rx_ = 0, states_tx_ = 0;
  double last_nonzero_time_ = -1e300;
  protocol::HostCommand last_cmd_;
};

/// \brief The simulator on a pseudo-terminal pair: the host opens `slavePath()` (or `linkPath`, a symlink kept
/// pointing at the current slave) as a serial port.
class PtyDevice {
 public:
  /// \brief Creates the pty (raw mode); throws std::runtime_error if the OS refuses. `link_path` may be empty.
  PtyDevice(DeviceSimulator& sim, const std::string& link_path = "");
  ~PtyDevice();
  /// \brief Reads host bytes, advances the simulator to `now`, writes the frames due. Returns bytes written.
  size_t step(double now);
  /// \brief Closes the master (the host sees a hang-up). reopen() creates a new pty and re-points the link.
  void hangup();
  void reopen();
  bool isOpen() const { return master_ >= 0; }
  const std::string& slavePath() const { return slave_path_; }
  const std::string& linkPath() const { return link_path_; }
  int masterFd() const { return master_; }
  uint64_t bytesReceived() const { return bytes_rx_; }
  uint64_t bytesWritten() const { return bytes_tx_; }
  uint64_t bytesDroppedFull() const { return dropped_full_; }

 private:
  void openPty();
  DeviceSimulator& sim_;
  std::string link_path_, slave_path_;
  int master_ = -1, slave_ = -1;
  std::vector<uint8_t> out_;
  uint64_t bytes_rx_ = 0, bytes_tx_ = 0, dropped_full_ = 0;
};

}  // namespace continuum_avoidance
