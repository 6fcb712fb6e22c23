#include "continuum_avoidance/core/setpoint_interpolator.h"

#include <cmath>

#include "continuum_avoidance/core/kinematics.h"

namespace continuum_avoidance {

SetpointInterpolator::SetpointInterpolator(int segments)
    : n_(segments),
      uv0_(Eigen::VectorXd::Zero(2 * segments)),
      uv1_(Eigen::VectorXd::Zero(2 * segments)),
      tmp_(Eigen::VectorXd::Zero(2 * segments)) {}

void SetpointInterpolator::uvAt(double now, Eigen::Ref<Eigen::VectorXd> uv) const {
  if (!(now < t1_)) {
    uv = uv1_;
    return;
  }
  const double s = std::max(0.0, (now - t0_) / (t1_ - t0_));  // t1_ > t0_ here (a jump has t1_ = t0_)
  uv = uv0_ + s * (uv1_ - uv0_);
}

bool SetpointInterpolator::set(double now, const Eigen::Ref<const Eigen::VectorXd>& q, double t_end) {
  if (q.size() != 2 * n_) return false;
  if (!q.allFinite() || !std::isfinite(now) || !std::isfinite(t_end)) {
    poisoned_ = has_ = true;  // evaluate() yields NaN: the controller latches
    return true;
  }
  if (has_ && !poisoned_) {
    uvAt(now, tmp_);
    uv0_ = tmp_;
  }
  thetaPhiToUV(q, uv1_);
  t0_ = now;
  if (!has_ || poisoned_ || !(t_end > now)) {  // first setpoint, or late: a jump
    uv0_ = uv1_;
    t1_ = now;
  } else {
    t1_ = t_end;
  }
  has_ = true;
  poisoned_ = false;
  return true;
}

bool SetpointInterpolator::evaluate(double now, Eigen::Ref<Eigen::VectorXd> q,
                                    Eigen::Ref<Eigen::VectorXd> uv_rate) const {
  if (!has_ || q.size() != 2 * n_ || uv_rate.size() != 2 * n_) return false;
  if (poisoned_ || !std::isfinite(now)) {
    q.setConstant(std::nan(""));
    uv_rate.setConstant(std::nan(""));
    return true;
  }
  uvAt(now, tmp_);
  uvToThetaPhi(tmp_, q);
  if (now >= t0_ && now < t1_)
    uv_rate = (uv1_ - uv0_) / (t1_ - t0_);
  else
    uv_rate.setZero();
  return true;
}

}  // namespace continuum_avoidance
