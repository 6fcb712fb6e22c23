#include "continuum_avoidance/core/tendon_map.h"

#include <Eigen/LU>
#include <cmath>

#include "continuum_avoidance/core/kinematics.h"

namespace continuum_avoidance {

TendonMap::TendonMap(const RobotModel& model) : model_(&model), A_(model.numTendons(), model.numJoints()) {
  A_.setZero();
  for (int i = 0; i < model.numTendons(); ++i) {
    const double sigma = model.tendonAngle(i);
    for (int j = 0; j <= model.tendonSegment(i); ++j) {
      const double r = model.segment(j).tendon_hole_radius;
      A_(i, 2 * j) = -r * std::cos(sigma);
      A_(i, 2 * j + 1) = -r * std::sin(sigma);
    }
  }
  for (int k = 0; k < model.numSegments(); ++k) {
    const int i0 = model.firstTendon(k), m = model.firstTendon(k + 1) - i0;
    const Eigen::MatrixXd B = A_.block(i0, 2 * k, m, 2);
    // The RobotModel guarantees two non-parallel tendons, so B^T B is invertible.
    own_normal_inv_.push_back((B.transpose() * B).inverse());
  }
}

void TendonMap::jointToActuator(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> delta_l) const {
  delta_l.setZero();
  for (int j = 0; j < model_->numSegments(); ++j) {
    const double u = q[2 * j] * std::cos(q[2 * j + 1]), v = q[2 * j] * std::sin(q[2 * j + 1]);
    delta_l += A_.col(2 * j) * u + A_.col(2 * j + 1) * v;
  }
}

double TendonMap::segmentFromOwnTendons(int k, const Eigen::Ref<const Eigen::VectorXd>& own_delta_l,
                                        const Eigen::Ref<const Eigen::VectorXd>& uv, Eigen::Vector2d& uv_k) const {
  const int i0 = model_->firstTendon(k), m = model_->firstTendon(k + 1) - i0;
  // rhs_i = delta_l_i minus the proximal segments' share; solve the normal equations of B (u, v) = rhs.
  auto rhs = [&](int i) { return own_delta_l[i] - A_.row(i0 + i).head(2 * k).dot(uv.head(2 * k)); };
  Eigen::Vector2d Btr = Eigen::Vector2d::Zero();
  for (int i = 0; i < m; ++i) Btr += A_.row(i0 + i).segment<2>(2 * k).transpose() * rhs(i);
  uv_k = own_normal_inv_[k] * Btr;
  double sq = 0.0;
  for (int i = 0; i < m; ++i) {
    const double e = A_.row(i0 + i).segment<2>(2 * k).dot(uv_k) - rhs(i);
    sq += e * e;
  }
  return std::sqrt(sq / m);
}

double TendonMap::actuatorToJoint(const Eigen::Ref<const Eigen::VectorXd>& delta_l, Eigen::Ref<Eigen::VectorXd> q) const {
  const int n = model_->numSegments();
  // q holds (u, v) while the segments are solved base to tip, then is converted in place.
  double sq = 0.0;
  for (int k = 0; k < n; ++k) {
    const int i0 = model_->firstTendon(k), m = model_->firstTendon(k + 1) - i0;
    Eigen::Vector2d uvk;
    const double res = segmentFromOwnTendons(k, delta_l.segment(i0, m), q, uvk);
    sq += res * res * m;
    q.segment<2>(2 * k) = uvk;
  }
  for (int k = 0; k < n; ++k) {
    const double u = q[2 * k], v = q[2 * k + 1], th = std::hypot(u, v);
    q[2 * k] = th;
    q[2 * k + 1] = th > 0.0 ? std::atan2(v, u) : 0.0;
  }
  return std::sqrt(sq / std::max(1, numTendons()));
}

void TendonMap::jacobianThetaPhi(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::MatrixXd> J) const {
  const int n = model_->numSegments();
  for (int k = 0; k < n; ++k) {
    const double th = q[2 * k], c = std::cos(q[2 * k + 1]), s = std::sin(q[2 * k + 1]);
    // u = th c, v = th s: d/dth = c d/du + s d/dv; d/dphi = th (c d/dv - s d/du)
    J.col(2 * k) = A_.col(2 * k) * c + A_.col(2 * k + 1) * s;
    J.col(2 * k + 1) = th * (A_.col(2 * k + 1) * c - A_.col(2 * k) * s);
  }
}

}  // namespace continuum_avoidance
