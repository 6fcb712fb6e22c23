#pragma once
/// \file attitude_controller.h
/// \brief The paper's dual-loop IMU attitude controller (Section II-B, eqs. (9)-(13)), per segment:
///
///     attitude loop   Omega*_k = Kp_a e_k + W_d,k uvdot_d,k,   e_k = rotvec(q_d,k * q_m,k^-1)   (multiplicative error;
///                     uvdot_d,k: the optional setpoint velocity feed-forward, W_d,k: W at the desired pose)
///     rate loop       uvdot_k  = W_k^+ Omega*_k + Kp_r e_w,k + Ki_r int e_w,k,  e_w,k = W_k^+ (Omega*_k - omega_k)
///     tendons         ldot     = A uvdot + pretension term,   motors  w_des = -ldot / r_spool
///     motor loop      u_i      = w_des,i + Kp_m e_i + Ki_m int e_i + Kd_m de_i/dt,  e_i = w_des,i - w_meas,i
///
/// q_d,k is segment k's desired end-disk attitude relative to its base, from the setpoint through the PCC map;
/// q_m,k = q_imu,k-1^-1 q_imu,k is the measured one (the base's orientation stands in for IMU -1). W_k (3 x 2) maps
/// segment k's (u, v) rates to its end disk's angular velocity relative to its base (kinematics.h); the rate loop
/// works in that 2-D actuated subspace so the unactuated twist axis cannot wind up the integrator.
/// The motor command u [rad/s] is the velocity command sent to the device's motor amplifier.
///
/// Guards (doc/conventions.md, "Attitude controller"): a NaN or non-unit IMU quaternion, a stale IMU, a NaN
/// setpoint, non-finite motor feedback or a dt over max_dt latch the controller (zero commands until reset()); dt <= 0
/// gives zero commands without touching any state. None of them reaches an integrator.
/// Model/Data split: the controller preallocates everything; step() neither allocates nor throws.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/core/imu_sample.h"
#include "continuum_avoidance/core/robot_model.h"
#include "continuum_avoidance/core/tendon_map.h"

namespace YAML {
class Node;
}

namespace continuum_avoidance {

/// \brief Rotation vector [rad] of the shortest rotation q (|result| in [0, pi]); q need not be unit.
Eigen::Vector3d rotationVector(const Eigen::Quaterniond& q);
/// \brief The multiplicative attitude error: rotation vector of q_d * q_m^-1 [rad], i.e. the rotation (in the
/// frame both are expressed in) that takes the measured attitude to the desired one: q_d = exp(e) q_m.
Eigen::Vector3d quaternionError(const Eigen::Quaterniond& q_desired, const Eigen::Quaterniond& q_measured);

/// \brief The configuration [theta_1, phi_1, ...] [rad] measured by the end-disk IMUs (n = model.numSegments()
/// samples, orientations in the world frame): segment k's relative attitude R_k-1^T R_k (R_-1 = the base's
/// orientation) through the inverse of the PCC end rotation, whose rotation vector is (-v, u, 0): theta = |(u, v)|,
/// phi = atan2(v, u) (phi = 0 at theta = 0); a measured twist component is ignored. Exact for theta < pi.
/// Returns false, with `q` untouched, if a quaternion is non-finite or (near) zero. Does not allocate.
bool configurationFromImus(const RobotModel& model, const ImuSample* imus, Eigen::Ref<Eigen::VectorXd> q);

/// \brief Gains and limits of one motor speed loop.
struct SpeedPidGains {
  double kp = 0.5;                 ///< [-]
  double ki = 10.0;                ///< [1/s]
  double kd = 0.0;                 ///< [s], on the measurement (no derivative kick on reference steps)
  double derivative_filter = 0.005;  ///< first-order filter time constant of the derivative [s]
  double integral_limit = 5.0;     ///< |integral term| limit [rad/s]
  double max_output = 45.0;        ///< |u| saturation [rad/s]
  double max_output_rate = 5000.0; ///< |du/dt| limit [rad/s^2]
};

/// \brief A motor speed PID with feed-forward, output saturation and rate limit, and conditional-integration
/// anti-windup: u = ref + kp e + I + kd dm, e = ref - meas, I += ki e dt only while unsaturated or when e reduces u.
class SpeedPid {
 public:
  /// \brief One update; dt > 0 [s] (the caller guarantees it). Returns u [rad/s]; `saturated` tells whether a
  /// limit was active.
  double update(const SpeedPidGains& g, double ref, double meas, double dt, bool& saturated);
  /// \brief Clears the integral, the filter and the output history (u starts from zero).
  void reset() { integral_ = deriv_ = u_ = 0.0, has_meas_ = false; }
  double integral() const { return integral_; }
  double output() const { return u_; }

 private:
  double integral_ = 0.0, deriv_ = 0.0, u_ = 0.0, prev_meas_ = 0.0;
  bool has_meas_ = false;
};

/// \brief Gains and limits (config/controller.yaml; every key documented there with its unit and default).
struct AttitudeControllerOptions {
  double attitude_kp = 8.0;           ///< attitude loop gain Kp_a [1/s]
  double max_attitude_rate = 2.0;     ///< |Omega*| limit [rad/s]
  double rate_kp = 0.5;               ///< rate loop proportional gain Kp_r [-]
  double rate_ki = 5.0;               ///< rate loop integral gain Ki_r [1/s]
  double rate_integral_limit = 0.5;   ///< |Ki_r int e_w| limit per segment [rad/s]
  double max_uv_rate = 3.0;           ///< |uvdot_k| limit per segment [rad/s]
  double spool_radius = 0.01;         ///< tendon spool radius r_spool [m]
  double max_motor_speed = 40.0;      ///< |w_des| limit [rad/s]; all motors are scaled together
  double max_motor_accel = 2000.0;    ///< |dw_des/dt| limit [rad/s^2]; all motors are scaled together
  double motor_kp = 0.5;              ///< motor speed loop proportional gain Kp_m [-]
  double motor_ki = 10.0;             ///< motor speed loop integral gain Ki_m [1/s]
  double motor_kd = 0.0;              ///< motor speed loop derivative gain Kd_m [s] (on the measurement)
  double motor_derivative_filter = 0.005;  ///< time constant of the derivative's low-pass filter [s]
  double motor_integral_limit = 5.0;  ///< |Ki_m int e| limit per motor [rad/s]
  double max_command = 45.0;          ///< output saturation |u| [rad/s]
  double max_command_rate = 5000.0;   ///< output rate limit |du/dt| [rad/s^2]
  double pretension = 0.0005;         ///< tendon take-up beyond the geometric length [m] (keeps antagonists taut)
  double pretension_gain = 5.0;       ///< gain of the tautness loop [1/s]
  double max_pretension_speed = 0.005;  ///< tendon speed limit of the tautness loop [m/s]
  double imu_timeout = 0.006;         ///< an IMU sample older than this is stale [s]
  double max_dt = 0.05;               ///< a step more than this after the previous one latches [s]
  double quaternion_norm_tolerance = 0.1;  ///< accepted |q| in [1 - tol, 1 + tol]
  double max_imu_rate = 30.0;         ///< |gyro| above this is implausible [rad/s]

  /// \brief Loads and validates (all problems at once); throws ConfigError naming every bad key.
  static AttitudeControllerOptions fromYaml(const YAML::Node& node, const std::string& source);
  static AttitudeControllerOptions fromYamlFile(const std::string& path);
  /// \brief Records every invalid value or relation.
  void validate(ProblemList& problems) const;
  /// \brief The motor loop's gains.
  SpeedPidGains motorGains() const {
    return SpeedPidGains{motor_kp, motor_ki, motor_kd, motor_derivative_filter, motor_integral_limit, max_command,
                         max_command_rate};
  }
};

/// \brief Outcome of one controller step.
enum class ControllerStatus {
  Ok,                 ///< commands computed
  FirstStep,          ///< no previous step (after construction or reset()): zero commands, timing initialised
  DtNonPositive,      ///< now <= previous step (or not finite): zero commands, no state touched
  DtTooLarge,         ///< the previous step is more than max_dt ago: latched
  SetpointInvalid,    ///< wrong size or non-finite setpoint: latched
  ImuInvalid,         ///< non-finite or non-unit quaternion, non-finite or implausible rate: latched
  ImuStale,           ///< an IMU sample older than imu_timeout (or never received): latched
  MotorStateInvalid,  ///< non-finite or wrong-size motor position/speed feedback: latched
  Latched,            ///< a previous fault latched (see latchedCause()): zero commands until reset()
};
const char* controllerStatusName(ControllerStatus s);

/// \brief Per-step outputs, preallocated (construct with the controller's sizes).
struct ControllerResult {
  ControllerResult(int segments, int motors);
  ControllerStatus status = ControllerStatus::FirstStep;
  int bad_index = -1;               ///< segment / IMU / motor index the status refers to (-1: none)
  double dt = 0.0;                  ///< time since the previous step [s] (0 if unknown)
  Eigen::VectorXd command;          ///< motor commands u [rad/s] (zeros unless Ok)
  Eigen::VectorXd desired_speed;    ///< motor speed references w_des [rad/s]
  Eigen::VectorXd tendon_velocity;  ///< tendon length rates [m/s] (negative = pulling)
  Eigen::VectorXd uv_rate;          ///< commanded (u, v) rates per segment [rad/s]
  Eigen::VectorXd measured_q;       ///< measured configuration [theta, phi, ...] from the IMUs [rad]
  Eigen::Matrix3Xd attitude_error;  ///< e_k per segment, in the segment's base frame [rad]
  Eigen::Matrix3Xd rate_reference;  ///< Omega*_k [rad/s]
  Eigen::Matrix3Xd measured_rate;   ///< measured end-disk rate relative to the segment base [rad/s]
  bool speed_limited = false;       ///< w_des was scaled down to max_motor_speed or max_motor_accel
  int saturated_motors = 0;         ///< motors whose u hit max_command or max_command_rate this step
};

/// \brief Controller counters (monotonic; reset() keeps them).
struct ControllerCounters {
  uint64_t steps = 0, ok_steps = 0;
  uint64_t latches = 0;                ///< faults that latched
  uint64_t dt_non_positive = 0;
  uint64_t imu_out_of_order = 0;       ///< samples older than the last accepted one, ignored
  uint64_t setpoint_clamped = 0;       ///< setpoints clamped to theta_max
  uint64_t speed_limited = 0;
  uint64_t command_saturated = 0;      ///< motor-steps at the output limits
};

/// \brief The controller: immutable model and options, preallocated state.
class AttitudeController {
 public:
  /// \brief Throws ConfigError on invalid options. Keeps a reference to `model` (it must outlive the controller).
  AttitudeController(const RobotModel& model, const AttitudeControllerOptions& options);

  /// \brief One control step at time `now` [s].
  /// \param setpoint desired configuration [theta_1, phi_1, ...] [rad] (size 2n)
  /// \param imus n samples, one per segment end disk (imus[k] on segment k's end disk)
  /// \param motor_position encoder positions [rad] (size m = tendons), zero at the straight pose
  /// \param motor_speed measured motor speeds [rad/s] (size m)
  ControllerStatus step(double now, const Eigen::Ref<const Eigen::VectorXd>& setpoint, const ImuSample* imus,
                        const Eigen::Ref<const Eigen::VectorXd>& motor_position,
                        const Eigen::Ref<const Eigen::VectorXd>& motor_speed, ControllerResult& out);
  /// \brief The same with a setpoint velocity feed-forward (a moving setpoint is then followed without the
  /// attitude loop's lag of |velocity| / Kp_a).
  /// \param setpoint_uv_rate d/dt of the setpoint in (u, v) = theta (cos phi, sin phi) coordinates
  /// [du_1, dv_1, ...] [rad/s] (size 2n; zero: no feed-forward). Non-finite or wrong size: SetpointInvalid (latched).
  /// It is dropped for a segment whose setpoint is clamped to theta_max.
  ControllerStatus step(double now, const Eigen::Ref<const Eigen::VectorXd>& setpoint,
                        const Eigen::Ref<const Eigen::VectorXd>& setpoint_uv_rate, const ImuSample* imus,
                        const Eigen::Ref<const Eigen::VectorXd>& motor_position,
                        const Eigen::Ref<const Eigen::VectorXd>& motor_speed, ControllerResult& out);

  /// \brief Clears the latch, the integrators, the filters and the timing (the next step is a FirstStep).
  void reset();
  bool latched() const { return latched_; }
  /// \brief The fault that latched (Ok if not latched).
  ControllerStatus latchedCause() const { return latched_ ? cause_ : ControllerStatus::Ok; }
  int latchedIndex() const { return cause_index_; }
  const ControllerCounters& counters() const { return counters_; }
  const AttitudeControllerOptions& options() const { return opt_; }
  int numSegments() const { return n_; }
  int numMotors() const { return m_; }
  /// \brief A result with the right sizes.
  ControllerResult makeResult() const { return ControllerResult(n_, m_); }
  /// \brief The integrator states (for tests): rate loop (2 x n) [rad/s] and motor loop (m) [rad/s].
  const Eigen::Matrix2Xd& rateIntegral() const { return rate_i_; }
  Eigen::VectorXd motorIntegral() const;

 private:
  ControllerStatus fail(ControllerStatus s, int index, ControllerResult& out);
  ControllerStatus validateImus(double now, const ImuSample* imus, int& bad);

  const RobotModel& model_;
  AttitudeControllerOptions opt_;
  TendonMap tendons_;
  int n_, m_;
  std::vector<Eigen::MatrixXd> null_proj_;  ///< per segment: projector onto its own tendons' null space
  // state
  bool has_prev_ = false;
  double prev_time_ = 0.0;
  bool latched_ = false;
  ControllerStatus cause_ = ControllerStatus::Ok;
  int cause_index_ = -1;
  std::vector<ImuSample> imu_;  ///< last accepted sample per IMU
  Eigen::Matrix2Xd rate_i_;
  std::vector<SpeedPid> pid_;
  SpeedPidGains gains_;
  Eigen::VectorXd prev_des_;
  // scratch
  Eigen::VectorXd uv_m_, l_enc_, l_geo_, tautness_, ldot_, zero_ff_;
  std::vector<Eigen::Matrix3d> R_world_;
  ControllerCounters counters_;
};

}  // namespace continuum_avoidance
