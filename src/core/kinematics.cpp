#include "continuum_avoidance/core/kinematics.h"

#include <algorithm>
#include <cmath>

namespace continuum_avoidance {
namespace {

/// The even functions of the bending angle a that the PCC map is made of, as functions of t = a^2:
///   H = sin a / a,  G = (1 - cos a) / a^2,  K = (a - sin a) / a^3,  and dH/dt, dG/dt.
/// Below a = 1 they come from their Taylor series (no cancellation, no trigonometry); above, from closed forms.
struct ArcFunctions {
  double H, G, K, Ht, Gt;
};

inline ArcFunctions arcFunctions(double t) {
  ArcFunctions f;
  if (t < 1.0) {
    // Horner evaluation of sum_n (-t)^n / (2n+m)!, n = 0..9 (truncation below 1e-17 for t < 1).
    static constexpr double inv_fact[] = {1.0,
                                          1.0,
                                          1.0 / 2,
                                          1.0 / 6,
                                          1.0 / 24,
                                          1.0 / 120,
                                          1.0 / 720,
                                          1.0 / 5040,
                                          1.0 / 40320,
                                          1.0 / 362880,
                                          1.0 / 3628800,
                                          1.0 / 39916800,
                                          1.0 / 479001600,
                                          1.0 / 6227020800,
                                          1.0 / 87178291200,
                                          1.0 / 1307674368000,
                                          1.0 / 20922789888000,
                                          1.0 / 355687428096000,
                                          1.0 / 6402373705728000,
                                          1.0 / 121645100408832000,
                                          1.0 / 2432902008176640000,
                                          1.0 / 51090942171709440000.0,
                                          1.0 / 1124000727777607680000.0};
    constexpr int N = 9;
    double H = 0, G = 0, K = 0, Ht = 0, Gt = 0;
    for (int n = N; n >= 0; --n) {
      const double sgn = (n % 2) ? -1.0 : 1.0;
      H = H * t + sgn * inv_fact[2 * n + 1];
      G = G * t + sgn * inv_fact[2 * n + 2];
      K = K * t + sgn * inv_fact[2 * n + 3];
      if (n >= 1) {
        Ht = Ht * t + sgn * n * inv_fact[2 * n + 1];
        Gt = Gt * t + sgn * n * inv_fact[2 * n + 2];
      }
    }
    f.H = H;
    f.G = G;
    f.K = K;
    f.Ht = Ht;
    f.Gt = Gt;
  } else {
    const double a = std::sqrt(t);
    const double s = std::sin(a), c = std::cos(a);
    const double omc = 2.0 * std::sin(0.5 * a) * std::sin(0.5 * a);  // 1 - cos a without cancellation
    f.H = s / a;
    f.G = omc / t;
    f.K = (a - s) / (a * t);
    f.Ht = (a * c - s) / (2.0 * a * t);
    f.Gt = (a * s - 2.0 * omc) / (2.0 * t * t);
  }
  return f;
}

inline Frame baseFrameOf(const KinematicsData& data, int k) { return k == 0 ? data.base : data.seg[k - 1].end; }

void convertToThetaPhi(const KinematicsData& data, int ncols_segments, Eigen::Matrix<double, 3, Eigen::Dynamic>& J) {
  for (int k = 0; k < ncols_segments; ++k) {
    const SegmentState& s = data.seg[k];
    const Eigen::Vector3d Ju = J.col(2 * k), Jv = J.col(2 * k + 1);
    J.col(2 * k) = Ju * s.cos_phi + Jv * s.sin_phi;
    J.col(2 * k + 1) = s.theta * (Jv * s.cos_phi - Ju * s.sin_phi);
  }
}

void propagate(const RobotModel& model, KinematicsData& data, bool derivatives) {
  const int n = model.numSegments();
  Frame prev = data.base;
  Frame local;
  Eigen::Vector3d dp[2], w[2];
  for (int k = 0; k < n; ++k) {
    SegmentState& s = data.seg[k];
    segmentLocalFrame(model.segment(k).length, 1.0, s.u, s.v, local, derivatives ? dp : nullptr,
                      derivatives ? w : nullptr);
    if (derivatives) {
      for (int c = 0; c < 2; ++c) {
        s.dp[c].noalias() = prev.R * dp[c];
        s.w[c].noalias() = prev.R * w[c];
      }
    }
    s.end.p.noalias() = prev.R * local.p;
    s.end.p += prev.p;
    s.end.R.noalias() = prev.R * local.R;
    prev = s.end;
  }
  data.has_derivatives = derivatives;
}

}  // namespace

void thetaPhiToUV(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> uv) {
  for (Eigen::Index k = 0; k + 1 < q.size(); k += 2) {
    const double th = q[k], ph = q[k + 1];
    uv[k] = th * std::cos(ph);
    uv[k + 1] = th * std::sin(ph);
  }
}

void uvToThetaPhi(const Eigen::Ref<const Eigen::VectorXd>& uv, Eigen::Ref<Eigen::VectorXd> q) {
  for (Eigen::Index k = 0; k + 1 < uv.size(); k += 2) {
    const double u = uv[k], v = uv[k + 1];
    const double th = std::hypot(u, v);
    q[k] = th;
    q[k + 1] = th > 0.0 ? std::atan2(v, u) : 0.0;
  }
}

KinematicsData::KinematicsData(const RobotModel& model)
    : base(model.base()),
      seg(model.numSegments()),
      Juv_lin(3, model.numJoints()),
      Juv_ang(3, model.numJoints()) {
  Juv_lin.setZero();
  Juv_ang.setZero();
  Frame prev = base;
  for (int k = 0; k < model.numSegments(); ++k) {
    seg[k].end = prev;
    seg[k].end.p += prev.R.col(2) * model.segment(k).length;
    prev = seg[k].end;
    for (int c = 0; c < 2; ++c) seg[k].dp[c].setZero(), seg[k].w[c].setZero();
  }
}

void segmentLocalFrame(double length, double f, double u, double v, Frame& T, Eigen::Vector3d* dp,
                       Eigen::Vector3d* w) {
  const double f2 = f * f;
  const double t = f2 * (u * u + v * v);
  const ArcFunctions af = arcFunctions(t);
  // Rotation vector r = f (-v, u, 0); R = I + H [r]x + G [r]x^2 (Rodrigues with a = |r|).
  const double rx = -f * v, ry = f * u;
  const double H = af.H, G = af.G;
  Eigen::Matrix3d& R = T.R;
  R(0, 0) = 1.0 - G * ry * ry;
  R(0, 1) = G * rx * ry;
  R(0, 2) = H * ry;
  R(1, 0) = G * rx * ry;
  R(1, 1) = 1.0 - G * rx * rx;
  R(1, 2) = -H * rx;
  R(2, 0) = -H * ry;
  R(2, 1) = H * rx;
  R(2, 2) = 1.0 - G * (rx * rx + ry * ry);
  // p = L f [f u G, f v G, H]
  const double Lf = length * f;
  T.p = Eigen::Vector3d(Lf * f * u * G, Lf * f * v * G, Lf * H);
  if (dp) {
    const double c3 = 2.0 * f2 * f * af.Gt;  // d(f G)/d(u^2+v^2) scaled: d/du of (f u G) = f G + 2 f^3 u^2 G_t
    dp[0] = Lf * Eigen::Vector3d(f * G + c3 * u * u, c3 * u * v, 2.0 * f2 * u * af.Ht);
    dp[1] = Lf * Eigen::Vector3d(c3 * u * v, f * G + c3 * v * v, 2.0 * f2 * v * af.Ht);
  }
  if (w) {
    // w_u = f J_l(r) e_y, w_v = -f J_l(r) e_x, J_l(r) = I + G [r]x + K [r]x^2 (left Jacobian of SO(3)).
    const double K = af.K;
    w[0] = f * Eigen::Vector3d(K * rx * ry, 1.0 - K * rx * rx, G * rx);
    w[1] = -f * Eigen::Vector3d(1.0 - K * ry * ry, K * rx * ry, -G * ry);
  }
}

void forwardKinematics(const RobotModel& model, KinematicsData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                       bool derivatives) {
  const int n = model.numSegments();
  for (int k = 0; k < n; ++k) {
    SegmentState& s = data.seg[k];
    s.theta = q[2 * k];
    s.phi = q[2 * k + 1];
    s.cos_phi = std::cos(s.phi);
    s.sin_phi = std::sin(s.phi);
    s.u = s.theta * s.cos_phi;
    s.v = s.theta * s.sin_phi;
  }
  propagate(model, data, derivatives);
}

void forwardKinematicsUV(const RobotModel& model, KinematicsData& data, const Eigen::Ref<const Eigen::VectorXd>& uv,
                         bool derivatives) {
  const int n = model.numSegments();
  for (int k = 0; k < n; ++k) {
    SegmentState& s = data.seg[k];
    s.u = uv[2 * k];
    s.v = uv[2 * k + 1];
    s.theta = std::hypot(s.u, s.v);
    if (s.theta > 0.0) {
      s.cos_phi = s.u / s.theta;
      s.sin_phi = s.v / s.theta;
      s.phi = std::atan2(s.v, s.u);
    } else {
      s.cos_phi = 1.0;
      s.sin_phi = 0.0;
      s.phi = 0.0;
    }
  }
  propagate(model, data, derivatives);
}

Frame frameAt(const RobotModel& model, const KinematicsData& data, double s) {
  s = std::clamp(s, 0.0, model.totalLength());
  const int k = model.segmentAt(s);
  const double L = model.segment(k).length;
  const double f = std::clamp((s - model.segmentStart(k)) / L, 0.0, 1.0);
  Frame local;
  segmentLocalFrame(L, f, data.seg[k].u, data.seg[k].v, local, nullptr, nullptr);
  return baseFrameOf(data, k) * local;
}

void diskFrames(const RobotModel& model, const KinematicsData& data, std::vector<Frame>& out) {
  const int nd = model.numDisks();
  Frame local;
  for (int i = 0; i < nd; ++i) {
    const int k = model.diskSegment(i);
    const double L = model.segment(k).length;
    const double f = (model.diskArcLength(i) - model.segmentStart(k)) / L;
    if (f >= 1.0) {
      out[i] = data.seg[k].end;
      continue;
    }
    segmentLocalFrame(L, f, data.seg[k].u, data.seg[k].v, local, nullptr, nullptr);
    const Frame& b = baseFrameOf(data, k);
    out[i].R.noalias() = b.R * local.R;
    out[i].p.noalias() = b.R * local.p;
    out[i].p += b.p;
  }
}

void bodyJacobian(const RobotModel& model, KinematicsData& data, double s, const Eigen::Vector3d& offset, Chart chart,
                  Eigen::Matrix<double, 3, Eigen::Dynamic>* Jv, Eigen::Matrix<double, 3, Eigen::Dynamic>* Jw) {
  s = std::clamp(s, 0.0, model.totalLength());
  const int k = model.segmentAt(s);
  const double L = model.segment(k).length;
  const double f = std::clamp((s - model.segmentStart(k)) / L, 0.0, 1.0);
  Frame local;
  Eigen::Vector3d dp[2], w[2];
  segmentLocalFrame(L, f, data.seg[k].u, data.seg[k].v, local, dp, w);
  const Frame& b = baseFrameOf(data, k);
  const Eigen::Vector3d off_local = local.R * offset;  // offset in segment k's base frame, from the cross-section origin
  const Eigen::Vector3d x = b.R * (local.p + off_local) + b.p;  // the point in the world
  if (Jv) Jv->setZero();
  if (Jw) Jw->setZero();
  for (int j = 0; j < k; ++j) {
    const SegmentState& sj = data.seg[j];
    const Eigen::Vector3d r = x - sj.end.p;
    for (int c = 0; c < 2; ++c) {
      if (Jv) Jv->col(2 * j + c) = sj.dp[c] + sj.w[c].cross(r);
      if (Jw) Jw->col(2 * j + c) = sj.w[c];
    }
  }
  for (int c = 0; c < 2; ++c) {
    if (Jv) Jv->col(2 * k + c).noalias() = b.R * (dp[c] + w[c].cross(off_local));
    if (Jw) Jw->col(2 * k + c).noalias() = b.R * w[c];
  }
  if (chart == Chart::ThetaPhi) {
    if (Jv) convertToThetaPhi(data, k + 1, *Jv);
    if (Jw) convertToThetaPhi(data, k + 1, *Jw);
  }
}

void tipJacobian(const RobotModel& model, KinematicsData& data, Chart chart,
                 Eigen::Matrix<double, 3, Eigen::Dynamic>* Jv, Eigen::Matrix<double, 3, Eigen::Dynamic>* Jw) {
  const int n = model.numSegments();
  const Eigen::Vector3d& x = data.seg[n - 1].end.p;
  for (int j = 0; j < n; ++j) {
    const SegmentState& sj = data.seg[j];
    const Eigen::Vector3d r = x - sj.end.p;
    for (int c = 0; c < 2; ++c) {
      if (Jv) Jv->col(2 * j + c) = sj.dp[c] + sj.w[c].cross(r);
      if (Jw) Jw->col(2 * j + c) = sj.w[c];
    }
  }
  if (chart == Chart::ThetaPhi) {
    if (Jv) convertToThetaPhi(data, n, *Jv);
    if (Jw) convertToThetaPhi(data, n, *Jw);
  }
}

}  // namespace continuum_avoidance
