#include "continuum_avoidance/core/body_cover.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace continuum_avoidance {

double grownRadius(double r, double L, int k, double theta, double* dr_dtheta) {
  theta = std::abs(theta);
  const double kk = static_cast<double>(k);
  const double x = theta / (2.0 * kk);
  const double sx = std::sin(0.5 * x), cx = std::cos(x);
  const double h = 2.0 * sx * sx / cx;                      // sec(x) - 1 without cancellation
  const double dh = std::sin(x) / (cx * cx) / (2.0 * kk);   // dh/dtheta
  double A, dA;                                             // A = h / theta, dA/dtheta
  if (theta < 1e-4) {
    const double k2 = kk * kk;
    A = theta / (8.0 * k2) + 5.0 * theta * theta * theta / (384.0 * k2 * k2);
    dA = 1.0 / (8.0 * k2) + 15.0 * theta * theta / (384.0 * k2 * k2);
  } else {
    A = h / theta;
    dA = (dh * theta - h) / (theta * theta);
  }
  if (dr_dtheta) *dr_dtheta = L * dA + r * dh;
  return r + L * A + r * h;
}

int PieceShape::support(const Eigen::Vector3d& d, Eigen::Vector3d& out) const {
  const BodyPiece& p = *piece;
  int best_id = 0;
  double best = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < 2; ++a) {
    const CrossSection& cs = p.cs[a];
    const double x = d.dot(cs.e1), y = d.dot(cs.e2);
    int bj = 0;
    double bv = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < m; ++j) {
      const double val = cos_psi[j] * x + sin_psi[j] * y;
      if (val > bv) bv = val, bj = j;
    }
    const double h = d.dot(cs.c) + p.R * bv;
    if (h > best) best = h, best_id = a * m + bj;
  }
  out = vertex(best_id);
  return best_id;
}

Eigen::Vector3d PieceShape::vertex(int id) const {
  const int a = id / m, j = id % m;
  const CrossSection& cs = piece->cs[a];
  return cs.c + piece->R * (cos_psi[j] * cs.e1 + sin_psi[j] * cs.e2);
}

BodyCover::BodyCover(const RobotModel& model, int k, int m) : k_(k), m_(m) {
  if (k < 2 || k > 256) throw std::invalid_argument("pieces_per_segment must be in [2, 256] (got " + std::to_string(k) + ")");
  if (m < 3 || m > 256) throw std::invalid_argument("polygon_sides must be in [3, 256] (got " + std::to_string(m) + ")");
  pieces_.resize(static_cast<size_t>(model.numSegments() * k));
  for (int s = 0; s < model.numSegments(); ++s)
    for (int i = 0; i < k; ++i) {
      BodyPiece& p = pieces_[s * k + i];
      p.segment = s;
      p.index = i;
      p.f0 = static_cast<double>(i) / k;
      p.f1 = i + 1 == k ? 1.0 : static_cast<double>(i + 1) / k;
    }
  cos_.resize(m);
  sin_.resize(m);
  for (int j = 0; j < m; ++j) {
    cos_[j] = std::cos(2.0 * M_PI * j / m);
    sin_[j] = std::sin(2.0 * M_PI * j / m);
  }
}

void BodyCover::update(const RobotModel& model, const KinematicsData& data) {
  const double sec_m = 1.0 / std::cos(M_PI / m_);
  Frame step, cur;
  for (int s = 0; s < model.numSegments(); ++s) {
    const SegmentParams& sp = model.segment(s);
    const SegmentState& st = data.seg[s];
    double dr = 0.0;
    const double rg = grownRadius(sp.disk_radius, sp.length, k_, st.theta, &dr);
    const double R = rg * sec_m, dR = dr * sec_m;
    // Cross-section frames by recurrence: frame(i+1) = frame(i) * (the constant sub-arc transform).
    segmentLocalFrame(sp.length, 1.0 / k_, st.u, st.v, step, nullptr, nullptr);
    cur = s == 0 ? data.base : data.seg[s - 1].end;
    for (int i = 0; i < k_; ++i) {
      BodyPiece& p = pieces_[s * k_ + i];
      p.R = R;
      p.dR_dtheta = dR;
      p.cs[0].c = cur.p;
      p.cs[0].e1 = cur.R.col(0);
      p.cs[0].e2 = cur.R.col(1);
      if (i + 1 == k_) {
        cur = st.end;  // exact segment end (no accumulated rounding at the tip)
      } else {
        const Eigen::Vector3d np = cur.R * step.p + cur.p;
        const Eigen::Matrix3d nR = cur.R * step.R;
        cur.p = np;
        cur.R = nR;
      }
      p.cs[1].c = cur.p;
      p.cs[1].e1 = cur.R.col(0);
      p.cs[1].e2 = cur.R.col(1);
      p.sphere_c = 0.5 * (p.cs[0].c + p.cs[1].c);
      p.sphere_r = 0.5 * (p.cs[1].c - p.cs[0].c).norm() + R;
    }
  }
}

}  // namespace continuum_avoidance
