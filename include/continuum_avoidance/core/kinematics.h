#pragma once
/// \file kinematics.h
/// \brief Piecewise-constant-curvature (PCC) forward kinematics and analytic Jacobians.
///
/// Convention (doc/conventions.md): configuration q = [theta_1, phi_1, ..., theta_n, phi_n] with bending angle
/// theta_k in [0, theta_max] [rad] and bending-plane angle phi_k in [-pi, pi] [rad], measured from the local x axis of
/// segment k's base frame. In that frame, at arc length sigma in [0, L] of the segment (a = theta * sigma / L):
///
///     p(sigma) = (L / theta) [cos phi (1 - cos a), sin phi (1 - cos a), sin a]
///     R(sigma) = Rz(phi) Ry(a) Rz(-phi)
///
/// Segment k+1's base frame is segment k's end frame (no twist between segments). Everything is evaluated through the
/// singularity-free chart (u, v) = (theta cos phi, theta sin phi), with series expansions near theta = 0, so values
/// and Jacobians are exact and NaN-free at the straight pose. In the (theta, phi) chart the phi column vanishes at
/// theta = 0 (the chart is singular there); the IK works in (u, v).
///
/// Model/Data split: RobotModel is immutable; KinematicsData holds every buffer, allocated once in its constructor.
/// No function here allocates.

#include <Eigen/Core>
#include <vector>

#include "continuum_avoidance/core/robot_model.h"

namespace continuum_avoidance {

/// \brief The coordinates in which a Jacobian's columns are expressed.
enum class Chart {
  ThetaPhi,  ///< columns d/dtheta_k, d/dphi_k (singular at theta_k = 0)
  UV         ///< columns d/du_k, d/dv_k with (u, v) = (theta cos phi, theta sin phi) (smooth everywhere)
};

/// \brief Converts q = [theta, phi, ...] to uv = [u, v, ...]. Negative theta is allowed (it flips the plane).
void thetaPhiToUV(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> uv);
/// \brief Converts uv = [u, v, ...] to q = [theta, phi, ...], theta >= 0, phi in [-pi, pi] (phi = 0 at the origin).
void uvToThetaPhi(const Eigen::Ref<const Eigen::VectorXd>& uv, Eigen::Ref<Eigen::VectorXd> q);

/// \brief Per-segment kinematic state after forwardKinematics().
struct SegmentState {
  double theta = 0.0, phi = 0.0;  ///< bending angle and plane [rad]
  double u = 0.0, v = 0.0;        ///< (theta cos phi, theta sin phi) [rad]
  double cos_phi = 1.0, sin_phi = 0.0;
  Frame end;  ///< world frame of the segment's end disk (the next segment's base)
  /// World-frame derivatives of this segment's end with respect to (u, v), valid if derivatives were requested:
  /// the end origin moves by dp[c] and the end frame rotates by w[c] per unit of coordinate c (0 = u, 1 = v).
  Eigen::Vector3d dp[2], w[2];
};

/// \brief Preallocated workspace and results of the kinematics functions (pinocchio's Data).
class KinematicsData {
 public:
  explicit KinematicsData(const RobotModel& model);
  /// \brief World frame of the robot base (= model.base()).
  Frame base;
  /// \brief One entry per segment.
  std::vector<SegmentState> seg;
  /// \brief True if the last forwardKinematics() call computed segment derivatives.
  bool has_derivatives = false;
  /// \brief Scratch for Jacobians in the (u, v) chart, 3 x 2n.
  Eigen::Matrix<double, 3, Eigen::Dynamic> Juv_lin, Juv_ang;
  /// \brief Tip frame in the world (the last segment's end).
  const Frame& tip() const { return seg.back().end; }
};

/// \brief Evaluates all segment end frames for q = [theta_1, phi_1, ...] (size 2n, not checked for speed).
/// With `derivatives`, also the per-segment (u, v) derivatives needed by the Jacobian functions.
void forwardKinematics(const RobotModel& model, KinematicsData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                       bool derivatives = true);

/// \brief Same as forwardKinematics() but from uv = [u_1, v_1, ...].
void forwardKinematicsUV(const RobotModel& model, KinematicsData& data, const Eigen::Ref<const Eigen::VectorXd>& uv,
                         bool derivatives = true);

/// \brief World frame of the backbone cross-section at arc length s [m] from the base (clamped to [0, L_total]).
/// Requires a prior forwardKinematics() call.
Frame frameAt(const RobotModel& model, const KinematicsData& data, double s);

/// \brief Fills `out` (resized by the caller to model.numDisks()) with the world frame of every disk.
void diskFrames(const RobotModel& model, const KinematicsData& data, std::vector<Frame>& out);

/// \brief Jacobians of a body point: the point at `offset` [m] in the cross-section frame at arc length s [m].
///
/// Jv (3 x 2n) maps configuration rates to the point's linear velocity [m/s] in the world frame; Jw (3 x 2n) to
/// the cross-section frame's angular velocity [rad/s] in the world frame. Columns of segments beyond the one
/// containing s are zero. Either output may be null. Requires forwardKinematics(..., derivatives = true).
void bodyJacobian(const RobotModel& model, KinematicsData& data, double s, const Eigen::Vector3d& offset,
                  Chart chart, Eigen::Matrix<double, 3, Eigen::Dynamic>* Jv,
                  Eigen::Matrix<double, 3, Eigen::Dynamic>* Jw);

/// \brief Jacobians of the tip origin (linear) and tip frame (angular), as bodyJacobian(total length, 0).
void tipJacobian(const RobotModel& model, KinematicsData& data, Chart chart,
                 Eigen::Matrix<double, 3, Eigen::Dynamic>* Jv, Eigen::Matrix<double, 3, Eigen::Dynamic>* Jw);

/// \brief The local PCC map of one segment, evaluated at bending fraction f in [0, 1] of its length L.
///
/// Outputs, in the segment's base frame: the frame T at arc f*L, and if dp/w are non-null the derivatives with
/// respect to (u, v) of its origin (dp[0], dp[1]) and its rotation (w[0], w[1], as angular velocity vectors).
/// Exposed for the body geometry (distance) code and for tests.
void segmentLocalFrame(double length, double f, double u, double v, Frame& T, Eigen::Vector3d* dp,
                       Eigen::Vector3d* w);

}  // namespace continuum_avoidance
