#pragma once
/// \file motor_driver.h
/// \brief The link-level safety logic of the motor driver, ROS-free so that the ROS node stays thin.
///
/// Promises (doc/motor_protocol.md, "Driver safety behaviour"):
/// - no state frame for `comm_lost_periods` state periods (or a transport error): COMM_LOST, stop commanding, close,
///   reconnect with exponential back-off; after the reconnect, HOLD until an explicit enable();
/// - after any fault or reconnect: HOLD (motors disabled, measured state published) until enable(); a command
///   stamped before the enable is never forwarded, so nothing resumes an old command;
/// - a motor error bit on any motor stops all tendons together (zero velocity + disable) and latches FAULT until
///   reset() and then enable();
/// - estop() latches in every state; reset() clears the latch into HOLD and never resumes motion;
/// - `refuse_to_open` (bag replay / use_sim_time): the port is never opened;
/// - shutdown(): zero velocity + disable, close.
/// Time is a plain double [s] on a monotonic clock supplied by the caller. poll() and sendVelocities() do not
/// allocate (except when recording an OS error text on a failure event) and never throw.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/core/imu_sample.h"
#include "continuum_avoidance/core/motor_link.h"

namespace YAML {
class Node;
}

namespace continuum_avoidance {

/// \brief Driver options (config/motor_driver.yaml).
struct MotorDriverOptions {
  std::string transport = "serial";  ///< "serial" or "can"
  SerialLinkOptions serial;          ///< port and baud (transport serial)
  CanLinkOptions can;                ///< interface (transport can)
  int motor_count = 12;              ///< motors the device must report
  int imu_count = 3;                 ///< IMUs the device must report
  double counts_per_rev = 4096.0;    ///< encoder counts per motor (spool) revolution
  double state_period = 0.002;       ///< expected period of the device's state frames [s]
  int comm_lost_periods = 3;         ///< missing state periods before COMM_LOST
  double command_timeout = 0.02;     ///< no new velocity command for this long while enabled: send zeros [s]
  double max_speed = 50.0;           ///< velocity commands are saturated to +-max_speed [rad/s] (and counted)
  double connect_timeout = 0.5;      ///< after opening the port, wait this long for the first state frame [s]
  double heartbeat_period = 0.01;    ///< heartbeat (or e-stop repeat) period while not commanding [s]
  double reconnect_initial = 0.05;   ///< first reconnect delay [s]
  double reconnect_max = 1.0;        ///< reconnect delay cap [s] (doubling from reconnect_initial)
  bool refuse_to_open = false;       ///< never open the port (set when use_sim_time is true: bag replay)

  /// \brief Loads and validates; throws ConfigError naming every bad key (source = `source`).
  static MotorDriverOptions fromYaml(const YAML::Node& node, const std::string& source);
  static MotorDriverOptions fromYamlFile(const std::string& path);
  /// \brief Adds a problem for every invalid field (and relation) to `problems`.
  void validate(ProblemList& problems) const;
};

/// \brief The driver's state, in priority order of the safe states.
enum class DriverState {
  Idle,        ///< start() not called yet
  Refused,     ///< replay interlock: the port is never opened
  Connecting,  ///< port open, waiting for the first state frame
  Hold,        ///< connected; motors disabled; waiting for enable()
  Enabled,     ///< forwarding velocity commands
  CommLost,    ///< no state frames / transport error: not commanding, reconnecting with back-off
  Fault,       ///< a motor error bit: all tendons stopped; reset() then enable()
  EStop,       ///< e-stop latched; reset() goes to Hold, never to Enabled
  Shutdown,    ///< shutdown() done; the port is closed
};
const char* driverStateName(DriverState s);

/// \brief Why the driver is in its state (the last event).
enum class DriverReason {
  None,
  NotStarted,
  ReplayInterlock,        ///< refuse_to_open is set
  OpenFailed,             ///< the port could not be opened (see lastError())
  WaitingForState,        ///< port open, no state frame yet
  StateTimeout,           ///< no state frame for comm_lost_periods periods
  LinkError,              ///< transport error (hang-up, I/O error, bus-off)
  BadDeviceState,         ///< the device reports a different motor/IMU count
  Reconnected,            ///< the link is back: hold until enable()
  EnableRequested,
  DisableRequested,
  MotorError,             ///< a motor error bit
  DeviceDisabled,         ///< the device disabled itself (its watchdog) while enabled
  EStopRequested,
  ResetDone,              ///< reset() cleared a latch: hold until enable()
  ShutdownRequested,
};
const char* driverReasonName(DriverReason r);

/// \brief Result of sendVelocities().
enum class CommandResult {
  Sent,          ///< forwarded (possibly saturated: see counters)
  NotEnabled,    ///< rejected: the driver is not Enabled
  Stale,         ///< rejected: stamped before the last enable()
  NonFinite,     ///< rejected: NaN or infinity; zeros were sent instead
  BadSize,       ///< rejected: wrong number of motors
  LinkFailed,    ///< the link failed while sending
};
const char* commandResultName(CommandResult r);

/// \brief Driver counters (monotonic).
struct DriverCounters {
  uint64_t states = 0;               ///< state frames accepted
  uint64_t comm_lost = 0;            ///< COMM_LOST events
  uint64_t reconnect_attempts = 0;
  uint64_t reconnects = 0;           ///< successful reconnects (state frames flowing again)
  uint64_t commands_sent = 0;
  uint64_t commands_rejected = 0;    ///< NotEnabled, Stale, NonFinite, BadSize
  uint64_t commands_saturated = 0;   ///< commands with at least one velocity clipped to max_speed
  uint64_t command_timeouts = 0;     ///< zero commands sent by the host-side dead-man
  uint64_t motor_faults = 0;
  uint64_t estops = 0;
};

/// \brief The motor driver: owns a MotorLink and applies the safety rules above.
class MotorDriver {
 public:
  /// \brief Takes ownership of `link` (nullptr: built from options.transport). Throws ConfigError on bad options.
  MotorDriver(const MotorDriverOptions& options, std::unique_ptr<MotorLink> link = nullptr);
  ~MotorDriver();

  /// \brief Opens the link (or enters Refused). Call once.
  void start(double now);
  /// \brief Reads the link, applies timeouts, reconnects, heartbeats. Call at least once per state period.
  DriverState poll(double now);
  /// \brief Forwards motor velocity commands [rad/s] (size motor_count) stamped `stamp` [s], if Enabled.
  CommandResult sendVelocities(const Eigen::Ref<const Eigen::VectorXd>& velocity, double stamp, double now);

  /// \brief Hold -> Enabled (only from Hold with fresh state and no error bits). Returns false, with the state
  /// unchanged, otherwise.
  bool enable(double now);
  /// \brief Enabled -> Hold.
  void disable(double now);
  /// \brief Latches the e-stop in any state (sent to the device at once and repeated).
  void estop(double now);
  /// \brief Clears an e-stop or fault latch into Hold (the device is told ClearFaults). Never enables.
  /// Returns false if there was nothing to reset.
  bool reset(double now);
  /// \brief Sends zero velocity and disable, closes the link; the driver then stays in Shutdown.
  void shutdown(double now);

  DriverState state() const { return state_; }
  DriverReason reason() const { return reason_; }
  /// \brief True if the last device state is at most comm_lost_periods periods old.
  bool stateFresh(double now) const;
  /// \brief The last state frame (valid if hasState()).
  const protocol::DeviceState& deviceState() const { return dev_; }
  bool hasState() const { return has_state_; }
  /// \brief Host time the last state frame was received [s].
  double lastStateTime() const { return last_state_time_; }
  /// \brief Motor positions [rad] from the encoders (size motor_count).
  void motorPositions(Eigen::Ref<Eigen::VectorXd> out) const;
  /// \brief Motor speeds [rad/s] (size motor_count).
  void motorSpeeds(Eigen::Ref<Eigen::VectorXd> out) const;
  /// \brief OR of all motors' status bits.
  uint16_t motorStatusOr() const;
  /// \brief IMU k as a controller sample; its stamp is the host time of the state frame in which the device's IMU
  /// counter last changed (a silent IMU keeps an old stamp and goes stale in the controller).
  const ImuSample& imu(int k) const { return imu_[k]; }
  /// \brief The last velocities forwarded to the device [rad/s] (zeros after any stop).
  const Eigen::VectorXd& lastSent() const { return last_sent_; }
  const DriverCounters& counters() const { return counters_; }
  const MotorLink& link() const { return *link_; }
  MotorLink& link() { return *link_; }
  const MotorDriverOptions& options() const { return opt_; }
  /// \brief The last link error text (empty if none).
  const std::string& lastError() const { return last_error_; }
  /// \brief Sequence number of the last frame sent (the device echoes it in DeviceState::echo_seq).
  uint8_t lastSeq() const { return seq_; }
  /// \brief Current reconnect delay [s].
  double reconnectDelay() const { return backoff_; }

 private:
  enum class Conn { Closed, Waiting, Up };
  void updateState();
  void stopMotors(double now, bool disable);  ///< zero velocity (+ disable), best effort
  void loseComm(double now, DriverReason r);
  void tryOpen(double now);
  bool sendCmd(protocol::MsgType type, double now);
  void onState(double now);

  MotorDriverOptions opt_;
  std::unique_ptr<MotorLink> link_;
  DriverState state_ = DriverState::Idle;
  DriverReason reason_ = DriverReason::NotStarted;
  protocol::DeviceState dev_;
  bool has_state_ = false;
  bool ever_connected_ = false;
  bool started_ = false, refused_ = false, shut_down_ = false;
  bool estop_latched_ = false, fault_latched_ = false, enabled_ = false;
  bool pending_reset_ = false, pending_enable_ = false;
  uint8_t reset_seq_ = 0, enable_seq_ = 0;
  Conn conn_ = Conn::Closed;
  double last_state_time_ = -1e300;
  double open_time_ = 0.0;
  double next_reconnect_ = 0.0;
  double backoff_ = 0.0;
  double last_tx_ = -1e300;
  double last_command_ = -1e300;  ///< host time of the last forwarded velocity command
  double enable_time_ = 1e300;
  bool zero_sent_ = false;
  uint8_t seq_ = 0;
  std::vector<ImuSample> imu_;
  std::vector<uint8_t> imu_counter_;
  Eigen::VectorXd last_sent_;
  protocol::HostCommand cmd_;
  DriverCounters counters_;
  std::string last_error_;
};

}  // namespace continuum_avoidance
