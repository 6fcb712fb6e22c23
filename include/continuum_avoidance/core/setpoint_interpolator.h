#pragma once
/// \file setpoint_interpolator.h
/// \brief Bridges the tracker's rate (100 Hz) and the controller's (500 Hz): a first-order hold of the configuration
/// setpoint with its velocity as the controller's feed-forward (AttitudeController::step with setpoint_uv_rate).
///
/// A new setpoint q_new that should be in place at t_end, given at `now`, starts a ramp from the value currently
/// commanded (at `now`) to q_new, linear in the (u, v) = theta (cos phi, sin phi) coordinates (continuous through
/// theta = 0 and the phi wrap, unlike a (theta, phi) ramp), ending at t_end; after t_end the setpoint holds q_new
/// with zero velocity. A late setpoint (t_end <= now) or the first one is a jump with zero velocity.
/// A non-finite setpoint is stored as such: evaluate() then yields NaN, and the controller latches SetpointInvalid
/// (NaN is never turned into a number here). Does not allocate after construction; never throws after it.

#include <Eigen/Core>

namespace continuum_avoidance {

class SetpointInterpolator {
 public:
  /// \brief For `segments` segments (setpoints of size 2 * segments).
  explicit SetpointInterpolator(int segments);

  /// \brief Starts a ramp to `q` [theta_1, phi_1, ...] [rad], to be reached at `t_end` [s]. Returns false (nothing
  /// changed) on a wrong size; a non-finite q or time is stored and poisons evaluate() until the next set()/clear().
  bool set(double now, const Eigen::Ref<const Eigen::VectorXd>& q, double t_end);
  /// \brief The setpoint at `now`: configuration [rad] and its (u, v) velocity [rad/s]. Returns false (outputs
  /// untouched) if no setpoint was ever set (or after clear()).
  bool evaluate(double now, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> uv_rate) const;
  /// \brief Forgets every setpoint.
  void clear() { has_ = poisoned_ = false; }
  bool hasSetpoint() const { return has_; }
  /// \brief Time the current ramp ends [s].
  double endTime() const { return t1_; }

 private:
  /// value in (u, v) at `now`
  void uvAt(double now, Eigen::Ref<Eigen::VectorXd> uv) const;
  int n_;
  bool has_ = false, poisoned_ = false;
  double t0_ = 0.0, t1_ = 0.0;
  Eigen::VectorXd uv0_, uv1_;
  mutable Eigen::VectorXd tmp_;  ///< scratch
};

}  // namespace continuum_avoidance
