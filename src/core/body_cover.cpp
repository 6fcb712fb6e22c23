#include "continuum_avoidance/core/body_cover.h"

#include <algorithm>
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

namespace {
double diskDistance(const RobotModel& model, const KinematicsData& data, int s, double f, const Eigen::Vector3d& x) {
  const SegmentParams& sp = model.segment(s);
  Frame local;
  segmentLocalFrame(sp.length, f, data.seg[s].u, data.seg[s].v, local, nullptr, nullptr);
  const Frame& B = s == 0 ? data.base : data.seg[s - 1].end;
  const Eigen::Vector3d c = B.R * local.p + B.p;
  const Eigen::Vector3d t = B.R * local.R.col(2);
  const Eigen::Vector3d q = x - c;
  const double h = q.dot(t);
  const double radial = (q - h * t).norm();
  return std::hypot(h, std::max(radial - sp.disk_radius, 0.0));
}
}  // namespace

double exactTubeDistance(const RobotModel& model, const KinematicsData& data, const Eigen::Vector3d& x, int samples) {
  double best = std::numeric_limits<double>::infinity();
  for (int s = 0; s < model.numSegments(); ++s) {
    int bi = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= samples; ++i) {
      const double d = diskDistance(model, data, s, static_cast<double>(i) / samples, x);
      if (d < bd) bd = d, bi = i;
    }
    // Golden-section refinement on the bracketing interval.
    double a = std::max(0.0, (bi - 1.0) / samples), b = std::min(1.0, (bi + 1.0) / samples);
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = diskDistance(model, data, s, c, x), fd = diskDistance(model, data, s, d, x);
    for (int it = 0; it < 60; ++it) {
      if (fc < fd) {
        b = d, d = c, fd = fc, c = b - g * (b - a), fc = diskDistance(model, data, s, c, x);
      } else {
        a = c, c = d, fc = fd, d = a + g * (b - a), fd = diskDistance(model, data, s, d, x);
      }
    }
    best = std::min({best, bd, fc, fd});
  }
  return best;
}

namespace {
/// atan2 to about 1e-5 rad (octant reduction + odd polynomial); only used to pick a polygon vertex, which is then
/// checked against its two neighbours, so the support point is exact.
inline double fastAtan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double mx = std::max(ax, ay), mn = std::min(ax, ay);
  if (!(mx > 0.0)) return 0.0;
  const double a = mn / mx, s = a * a;
  double r = ((-0.0464964749 * s + 0.15931422) * s - 0.327622764) * s * a + a;
  if (ay > ax) r = 0.5 * M_PI - r;
  if (x < 0.0) r = M_PI - r;
  return y < 0.0 ? -r : r;
}
}  // namespace

namespace {
/// [m] absolute slack of the bounding volumes, over the relative 1e-12: the vertices' rounding is relative to the
/// robot's coordinates (metres from the world origin), not to a piece's small size.
constexpr double kBoundSlack = 1e-12;
}  // namespace

double pieceSphereRadius(const BodyPiece& p) {
  // A vertex of polygon a is c_a + R e with e a unit vector in the polygon's plane, so with w = c_a - centre,
  // |c_a + R e - centre|^2 = |w|^2 + R^2 + 2 R e.w <= |w|^2 + R^2 + 2 R |P_a w| (P_a: projection onto the plane).
  // The sphere holds every vertex, hence (being convex) their hull. For a straight piece P_a w = 0 (the chord is
  // normal to the end disks): sqrt(h^2 + R^2) instead of the h + R of the chord's half length h plus R.
  double r2 = 0.0;
  const Eigen::Vector3d centre = 0.5 * (p.cs[0].c + p.cs[1].c);
  for (const CrossSection& cs : p.cs) {
    const Eigen::Vector3d w = cs.c - centre;
    const double x = w.dot(cs.e1), y = w.dot(cs.e2);
    r2 = std::max(r2, w.squaredNorm() + p.R * p.R + 2.0 * p.R * std::sqrt(x * x + y * y));
  }
  return std::sqrt(r2) * (1.0 + 1e-12) + kBoundSlack;
}

double pieceHalfLength(const BodyPiece& p) {
  double tilt = 0.0;  // max_a |n_a x axis|
  for (const CrossSection& cs : p.cs) tilt = std::max(tilt, cs.e1.cross(cs.e2).cross(p.axis).norm());
  return (0.5 * (p.cs[1].c - p.cs[0].c).norm() + p.R * tilt) * (1.0 + 1e-12) + kBoundSlack;
}

double pieceCylinderDistance(const BodyPiece& p, const Eigen::Vector3d& x) {
  const Eigen::Vector3d w = x - p.sphere_c;
  const double a = w.dot(p.axis);
  const double radial = (w - a * p.axis).norm();
  const double da = std::max(0.0, std::abs(a) - p.half_length);
  const double dr = std::max(0.0, radial - (p.R * (1.0 + 1e-12) + kBoundSlack));
  return std::sqrt(da * da + dr * dr);
}

int PieceShape::support(const Eigen::Vector3d& d, Eigen::Vector3d& out) const {
  // Both polygons are searched (no square roots to decide which one can win): each by a hill-climb from its last
  // vertex, or on a polygon's first call from the other polygon's (the two frames differ by the small sub-arc
  // rotation, so the best vertices are the same or neighbours), or by angle.
  const BodyPiece& p = *piece;
  int best_id = 0;
  double best = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < 2; ++a) {
    const CrossSection& cs = p.cs[a];
    const double xa = d.dot(cs.e1), ya = d.dot(cs.e2);
    int j = hint[a] >= 0 ? hint[a] : hint[1 - a];
    if (j < 0 || j >= m) {
      // First call: the regular polygon's best vertex is the one nearest in angle to (x, y).
      double jf = std::floor(fastAtan2(ya, xa) * (m / (2.0 * M_PI)) + 0.5);  // in [-m/2, m/2]
      if (!(jf >= -m && jf <= m)) jf = 0.0;  // non-finite direction: any vertex, never out of range
      j = static_cast<int>(jf);
      if (j < 0) j += m;
      if (j >= m) j -= m;
    }
    // Hill-climb to the best vertex: x cos(psi_j) + y sin(psi_j) = |(x, y)| cos(psi_j - angle) is unimodal on the
    // cycle, so the local maximum is the global one (at most m / 2 steps; NaN compares false and stops at once).
    double bv = cos_psi[j] * xa + sin_psi[j] * ya;
    int dir = 0;
    {
      const int jp = j + 1 == m ? 0 : j + 1, jm = j == 0 ? m - 1 : j - 1;
      const double vp = cos_psi[jp] * xa + sin_psi[jp] * ya, vm = cos_psi[jm] * xa + sin_psi[jm] * ya;
      if (vp > bv && vp >= vm) bv = vp, j = jp, dir = 1;
      else if (vm > bv) bv = vm, j = jm, dir = -1;
    }
    for (int steps = 0; dir != 0 && steps < m; ++steps) {
      const int jn = dir > 0 ? (j + 1 == m ? 0 : j + 1) : (j == 0 ? m - 1 : j - 1);
      const double vn = cos_psi[jn] * xa + sin_psi[jn] * ya;
      if (!(vn > bv)) break;
      bv = vn, j = jn;
    }
    hint[a] = j;
    const double v = d.dot(cs.c) + p.R * bv;
    if (v > best) best = v, best_id = a * m + j;
  }
  const int a = best_id >= m ? 1 : 0, j = best_id - a * m;
  const CrossSection& cs = p.cs[a];
  out = cs.c + (p.R * cos_psi[j]) * cs.e1 + (p.R * sin_psi[j]) * cs.e2;
  return best_id;
}

Eigen::Vector3d PieceShape::vertex(int id) const {
  const int a = id >= m ? 1 : 0, j = id - a * m;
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
    // Every sub-arc of the segment is congruent, so the bounding sphere's radius and the bounding cylinder's half
    // length (pieceSphereRadius(), pieceCylinderDistance()) are the same for all its pieces: in the piece's start
    // frame the chord is step.p, so |P_a w_a| = |(p_x, p_y)| / 2 at both ends and |n_a x axis| = |(p_x, p_y)| / |p|.
    // The last piece ends at the exact segment end, not at the recurrence's frame: its bounds are computed from the
    // piece itself (the recurrence's rounding tilts it by up to ~1e-8 relative at k = 256).
    const double chord = step.p.norm(), pxy = std::sqrt(step.p.x() * step.p.x() + step.p.y() * step.p.y()), h = 0.5 * chord;
    const double sphere_r = std::sqrt(h * h + R * R + R * pxy) * (1.0 + 1e-12) + kBoundSlack;
    const double half_length = (h + (chord > 0.0 ? R * pxy / chord : 0.0)) * (1.0 + 1e-12) + kBoundSlack;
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
      if (i + 1 == k_) {
        const Eigen::Vector3d c = p.cs[1].c - p.cs[0].c;
        const double len = c.norm();
        p.axis = len > 0.0 ? Eigen::Vector3d(c / len) : Eigen::Vector3d(cur.R.col(2));
        p.sphere_r = pieceSphereRadius(p);
        p.half_length = pieceHalfLength(p);
      } else {
        p.sphere_r = sphere_r;
        p.half_length = half_length;
        p.axis = chord > 0.0 ? Eigen::Vector3d((p.cs[1].c - p.cs[0].c) * (1.0 / chord)) : Eigen::Vector3d(cur.R.col(2));
      }
    }
  }
}

}  // namespace continuum_avoidance
