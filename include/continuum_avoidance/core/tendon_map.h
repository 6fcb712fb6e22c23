#pragma once
/// \file tendon_map.h
/// \brief The robot-specific map between arc parameters and tendon lengths (cf. ros_control's SimpleTransmission).
///
/// Tendon i terminates at the end disk of segment k(i) and runs through the holes of every segment j <= k(i), at
/// that segment's hole radius r_j and at the tendon's angle sigma_i from the local x axis (segment frames do not
/// twist, so the angle is the same in every segment). Its length change from the straight pose is
///
///     delta_l_i = - sum_{j <= k(i)} r_j theta_j cos(phi_j - sigma_i)
///               = - sum_{j <= k(i)} r_j (u_j cos sigma_i + v_j sin sigma_i)        [m]
///
/// (negative = shortened, i.e. pulled). The map is linear in the (u, v) chart. Its inverse is exact for a segment's
/// own tendons once the proximal segments are known: solve the (least-squares, at least two non-parallel tendons)
/// 2x2 system for (u_k, v_k) after subtracting the proximal segments' share.

#include <Eigen/Core>

#include "continuum_avoidance/core/robot_model.h"

namespace continuum_avoidance {

/// \brief Tendon length changes <-> configuration. Immutable; allocation only in the constructor.
class TendonMap {
 public:
  explicit TendonMap(const RobotModel& model);

  /// \brief Number of tendons m.
  int numTendons() const { return static_cast<int>(A_.rows()); }

  /// \brief delta_l (size m) [m] from q = [theta_1, phi_1, ...] (size 2n).
  void jointToActuator(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> delta_l) const;

  /// \brief q = [theta_1, phi_1, ...] from delta_l, segment by segment (least squares per segment).
  /// Returns the RMS residual [m] of the fit (0 for a consistent delta_l).
  double actuatorToJoint(const Eigen::Ref<const Eigen::VectorXd>& delta_l, Eigen::Ref<Eigen::VectorXd> q) const;

  /// \brief (u_k, v_k) of segment k from its own tendons' delta_l (size of that segment's tendon count), given the
  /// (u, v) of all proximal segments in `uv` (entries 0..2k-1 are read). Returns the RMS residual [m].
  double segmentFromOwnTendons(int k, const Eigen::Ref<const Eigen::VectorXd>& own_delta_l,
                               const Eigen::Ref<const Eigen::VectorXd>& uv, Eigen::Vector2d& uv_k) const;

  /// \brief The constant matrix A (m x 2n) with delta_l = A * uv in the (u, v) chart.
  const Eigen::MatrixXd& uvMatrix() const { return A_; }

  /// \brief d(delta_l)/dq (m x 2n) in the (theta, phi) chart at q.
  void jacobianThetaPhi(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::MatrixXd> J) const;

 private:
  const RobotModel* model_;
  Eigen::MatrixXd A_;
  std::vector<Eigen::Matrix2d> own_normal_inv_;  ///< per segment: (B^T B)^-1 for its own tendon rows B
};

}  // namespace continuum_avoidance
