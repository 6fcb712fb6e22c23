#include "continuum_avoidance/core/distance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/core/gjk.h"
#include "continuum_avoidance/core/part_shape.h"

namespace continuum_avoidance {

std::vector<std::string> validateDistanceOptions(const DistanceOptions& o) {
  ProblemList pr;
  if (o.pieces_per_segment < 2 || o.pieces_per_segment > 256)
    pr.add("pieces_per_segment", "must be an integer in [2, 256] (got " + std::to_string(o.pieces_per_segment) + ")");
  if (o.polygon_sides < 3 || o.polygon_sides > 256)
    pr.add("polygon_sides", "must be an integer in [3, 256] (got " + std::to_string(o.polygon_sides) + ")");
  if (!std::isfinite(o.broad_phase_cutoff) || o.broad_phase_cutoff < 0.0)
    pr.add("broad_phase_cutoff", "must be a finite number >= 0 m (got " + std::to_string(o.broad_phase_cutoff) + ")");
  if (o.max_iterations < 4 || o.max_iterations > 10000)
    pr.add("max_iterations", "must be an integer in [4, 10000] (got " + std::to_string(o.max_iterations) + ")");
  if (!std::isfinite(o.tolerance) || o.tolerance <= 0.0 || o.tolerance > 1e-6)
    pr.add("tolerance", "must be in (0, 1e-6] m (got " + std::to_string(o.tolerance) + ")");
  return pr.items();
}

namespace {
const DistanceOptions& checked(const DistanceOptions& o) {
  const auto problems = validateDistanceOptions(o);
  if (!problems.empty()) throw ConfigError("distance options", problems);
  return o;
}

/// World derivatives of one cross-section frame with respect to its segment's (u, v).
struct CrossSectionDerivatives {
  Eigen::Vector3d D[2], W[2];
};
}  // namespace

struct DistanceEvaluator::Impl {
  Impl(const RobotModel& model, const DistanceOptions& o)
      : cover(model, o.pieces_per_segment, o.polygon_sides),
        k(o.pieces_per_segment),
        deriv(static_cast<size_t>(model.numSegments() * (o.pieces_per_segment + 1))),
        deriv_stamp(static_cast<size_t>(model.numSegments()), 0u),
        deriv_step(static_cast<size_t>(model.numSegments())),
        deriv_done(static_cast<size_t>(model.numSegments()), 0) {
    gopt.max_iterations = o.max_iterations;
    gopt.tolerance = o.tolerance;
  }
  BodyCover cover;
  int k;  // pieces per segment
  gjk::Options gopt;
  unsigned stamp = 1;
  mutable std::vector<CrossSectionDerivatives> deriv;  // per segment, for arc fractions i / k, i = 0 .. k
  mutable std::vector<unsigned> deriv_stamp;           // per segment
  struct SubArcStep {  // the constant sub-arc transform of a segment and its derivatives (per configuration)
    Frame step;
    Eigen::Vector3d ds[2], ws[2];
  };
  mutable std::vector<SubArcStep> deriv_step;  // per segment, valid with deriv_stamp
  mutable std::vector<int> deriv_done;         // per segment: entries 0 .. deriv_done computed (valid with the stamp)
  mutable std::vector<Frame> obstacle_pose;
  mutable std::vector<double> obstacle_radius;
  mutable std::vector<Eigen::Vector3d> obstacle_velocity;
  mutable std::vector<Frame> part_pose;        // allPairs: each obstacle part's world frame at t, obstacle-major
  mutable std::vector<double> part_radius;     // allPairs: each part's bounding radius

  /// Per-pair warm start: GJK search directions of the pair's last final simplex (n = 0: none).
  struct Warm {
    int n = 0;
    bool axis = false;  ///< a cylinder pair last solved by a shortcut (cylinderShortcut); else on the cylinder
    Eigen::Vector3d dir[3];
  };
  mutable std::vector<Warm> warm;        // (obstacle part slot) * pieces + piece
  mutable std::vector<int> part_offset;  // per obstacle: its first part slot
  mutable const Obstacle* warm_key = nullptr;  // the obstacle list the entries belong to
  mutable size_t warm_obstacles = 0, warm_parts = 0;

  /// The warm-start entry of a pair; the table is cleared (and sized: allocation only when the layout changes)
  /// when `obstacles` is not the list (same vector, same numbers of obstacles and parts) the entries were made for.
  Warm& warmEntry(const std::vector<Obstacle>& obstacles, int piece, int obstacle, int part) const {
    size_t parts = 0;
    for (const auto& o : obstacles) parts += o.parts.size();
    if (warm_key != obstacles.data() || warm_obstacles != obstacles.size() || warm_parts != parts) {
      part_offset.resize(obstacles.size());
      int off = 0;
      for (size_t o = 0; o < obstacles.size(); ++o) part_offset[o] = off, off += static_cast<int>(obstacles[o].parts.size());
      warm.assign(parts * static_cast<size_t>(cover.numPieces()), Warm());
      warm_key = obstacles.data();
      warm_obstacles = obstacles.size();
      warm_parts = parts;
    }
    return warm[static_cast<size_t>(part_offset[obstacle] + part) * cover.numPieces() + piece];
  }

  /// Derivatives of the cross-section frame at arc fraction (index + end) / k of the piece's segment. Computed per
  /// configuration, for fractions 0 .. (index + end) / k of a segment as far as the queries need them, by the
  /// recurrence the cover is built with:
  /// T_{i+1} = T_i S (S the constant sub-arc transform), so in the world D_{i+1} = D_i + W_i x (R_i s) + R_i ds and
  /// W_{i+1} = W_i + R_i ws (ds, ws: S's derivatives; D_0 = W_0 = 0, the segment's base does not depend on its own
  /// (u, v)). One trigonometric evaluation per segment instead of one per piece end.
  const CrossSectionDerivatives& derivatives(const RobotModel& model, const KinematicsData& data, int piece,
                                             int end) const {
    const BodyPiece& p = cover.piece(piece);
    const int s = p.segment;
    CrossSectionDerivatives* d = &deriv[static_cast<size_t>(s * (k + 1))];
    SubArcStep& sa = deriv_step[s];
    if (deriv_stamp[s] != stamp) {
      const SegmentState& st = data.seg[s];
      segmentLocalFrame(model.segment(s).length, 1.0 / k, st.u, st.v, sa.step, sa.ds, sa.ws);
      for (int c = 0; c < 2; ++c) d[0].D[c].setZero(), d[0].W[c].setZero();
      deriv_done[s] = 0;
      deriv_stamp[s] = stamp;
    }
    // The recurrence is run only as far as this query needs (pieces near the segment's base need few steps).
    const int want = p.index + end;
    for (int i = deriv_done[s]; i < want; ++i) {
      const CrossSection& cs = cover.piece(s * k + i).cs[0];
      Eigen::Matrix3d Ri;
      Ri.col(0) = cs.e1;
      Ri.col(1) = cs.e2;
      Ri.col(2) = cs.e1.cross(cs.e2);
      const Eigen::Vector3d rs = Ri * sa.step.p;
      for (int c = 0; c < 2; ++c) {
        d[i + 1].D[c] = d[i].D[c] + d[i].W[c].cross(rs) + Ri * sa.ds[c];
        d[i + 1].W[c] = d[i].W[c] + Ri * sa.ws[c];
      }
    }
    deriv_done[s] = std::max(deriv_done[s], want);
    return d[want];
  }

  /// d distance / d q of a pair: -n . (velocity of the body witness), the witness being the convex combination
  /// (ids, lambda) of piece vertices.
  void gradient(const RobotModel& model, const KinematicsData& data, int piece, const gjk::SignedResult& r,
                Chart chart, Eigen::VectorXd& g) const {
    g.setZero();
    if (r.size <= 0) return;
    const BodyPiece& p = cover.piece(piece);
    const PieceShape sh = cover.shape(piece);
    const int m = sh.m;
    const Eigen::Vector3d& n = r.normal;
    double lam[2] = {0.0, 0.0};
    Eigen::Vector3d M[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    Eigen::Vector3d xb = Eigen::Vector3d::Zero();
    for (int i = 0; i < r.size; ++i) {
      const int a = r.id_a[i] >= m ? 1 : 0;
      const Eigen::Vector3d v = sh.vertex(r.id_a[i]);
      lam[a] += r.lambda[i];
      M[a] += r.lambda[i] * (v - p.cs[a].c);
      xb += r.lambda[i] * v;
    }
    const int k = p.segment;
    const SegmentState& sk = data.seg[k];
    const double dR[2] = {p.dR_dtheta * sk.cos_phi, p.dR_dtheta * sk.sin_phi};
    const Eigen::Vector3d radial = (M[0] + M[1]) / p.R;
    double gk[2] = {-n.dot(radial) * dR[0], -n.dot(radial) * dR[1]};
    for (int a = 0; a < 2; ++a) {
      if (lam[a] == 0.0) continue;
      const CrossSectionDerivatives& d = derivatives(model, data, piece, a);
      for (int c = 0; c < 2; ++c) gk[c] -= lam[a] * n.dot(d.D[c]) + n.dot(d.W[c].cross(M[a]));
    }
    g[2 * k] = gk[0];
    g[2 * k + 1] = gk[1];
    for (int j = 0; j < k; ++j) {
      const SegmentState& sj = data.seg[j];
      const Eigen::Vector3d rr = xb - sj.end.p;
      for (int c = 0; c < 2; ++c) g[2 * j + c] = -n.dot(sj.dp[c] + sj.w[c].cross(rr));
    }
    if (chart == Chart::ThetaPhi) {
      for (int j = 0; j <= k; ++j) {
        const SegmentState& sj = data.seg[j];
        const double gu = g[2 * j], gv = g[2 * j + 1];
        g[2 * j] = gu * sj.cos_phi + gv * sj.sin_phi;
        g[2 * j + 1] = sj.theta * (gv * sj.cos_phi - gu * sj.sin_phi);
      }
    }
  }
};

DistanceEvaluator::DistanceEvaluator(const RobotModel& model, const DistanceOptions& options)
    : options_(checked(options)), impl_(std::make_shared<Impl>(model, options)) {}

int DistanceEvaluator::numPieces() const { return impl_->cover.numPieces(); }

const BodyCover& DistanceEvaluator::cover() const { return impl_->cover; }

void DistanceEvaluator::setConfiguration(const RobotModel& model, const KinematicsData& data) {
  impl_->cover.update(model, data);
  if (++impl_->stamp == 0) {  // wrapped: invalidate every cached entry
    std::fill(impl_->deriv_stamp.begin(), impl_->deriv_stamp.end(), 0u);
    impl_->stamp = 1;
  }
}

void DistanceEvaluator::clearWarmStart() {
  for (auto& w : impl_->warm) w.n = 0;
}

void DistanceEvaluator::pieceBoundingSphere(int piece, Eigen::Vector3d& center, double& radius) const {
  const BodyPiece& p = impl_->cover.piece(piece);
  center = p.sphere_c;
  radius = p.sphere_r;
}

namespace {
/// q - p for the closest points p on segment [p1, q1] and q = p2 + t (q2 - p2) on [p2, q2] (Ericson, Real-Time
/// Collision Detection, 5.1.9); zero for intersecting segments. t into `t_out` if non-null.
Eigen::Vector3d segmentSegmentDirection(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                                        const Eigen::Vector3d& p2, const Eigen::Vector3d& q2,
                                        double* t_out = nullptr) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (t_out) *t_out = 0.0;
  if (a <= 1e-300 && e <= 1e-300) return p2 - p1;
  if (a <= 1e-300) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-300) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-300 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) t = 0.0, s = std::clamp(-c / a, 0.0, 1.0);
      else if (t > 1.0) t = 1.0, s = std::clamp((b - c) / a, 0.0, 1.0);
    }
  }
  if (t_out) *t_out = t;
  return (p2 + t * d2) - (p1 + s * d1);
}
}  // namespace

void DistanceEvaluator::pairDistance(const RobotModel& model, KinematicsData& data, int piece,
                                     const std::vector<Obstacle>& obstacles, int obstacle, int part, double t,
                                     bool gradient, Chart chart, PairDistance& out) const {
  if (piece < 0 || piece >= numPieces() || obstacle < 0 || obstacle >= static_cast<int>(obstacles.size()) ||
      part < 0 || part >= static_cast<int>(obstacles[obstacle].parts.size()) || !std::isfinite(t)) {
    // Bad indices are a caller bug: report an untrusted contact rather than crash.
    out.piece = piece;
    out.obstacle = obstacle;
    out.part = part;
    out.culled = false;
    if (gradient && out.gradient.size() != model.numJoints()) out.gradient.resize(model.numJoints());
    out.segment = -1;
    out.trusted = false;
    out.distance = 0.0;
    out.normal = Eigen::Vector3d::UnitZ();
    out.point_on_body.setZero();
    out.point_on_obstacle.setZero();
    if (gradient) out.gradient.setZero();
    out.ddt = 0.0;
    return;
  }
  const Obstacle& ob = obstacles[obstacle];
  const ConvexPart& cp = ob.parts[part];
  PartShape B;
  B.set(cp, ob.poseAt(t) * cp.pose);
  const double no_stop = std::numeric_limits<double>::infinity();
  narrow(model, data, piece, B, ob.velocityAt(t), obstacle, part, gradient, chart, nullptr, no_stop, obstacles, out);
}

namespace {
/// Exact shortcuts for a piece A against a cylinder C, tried before GJK on the cylinder itself (whose curved rim
/// costs ~10 iterations). Each one brackets the distance between a lower and an upper bound, so it is exact:
///
/// Cap: C lies in the half-space below its cap plane (the cap facing A). If A's lowest point p toward that plane
/// (a support point) is above it at height z, every point of A is at least z from C (lower bound); if p's projection
/// q onto the plane falls inside the cap disk, q is a point of C at distance z from p (upper bound).
///
/// Axis: the capsule S + radius (S the axis segment) contains C, so GJK's lower bound of dist(A, S) minus the
/// radius is a lower bound of dist(A, C). With A's witness p, S's witness s and the unit normal n (A toward S), the
/// point q = s - radius n is at distance |s - p| - radius from p (s - p = |s - p| n), so if q is IN C (checked
/// directly: axial coordinate within the half height, radial distance within the radius) that value is also an
/// upper bound: dist(A, C) is bracketed by GJK's [lower, upper] (gap <= tolerance) minus the radius. That is the
/// case whenever the closest point of the axis is inside the segment (the lateral surface faces the piece).
///
/// Returns false (r untouched) when neither applies (a rim closest, the capsule overlapping A, no convergence), or
/// when the cap does not and `try_axis` is false (the caller's guess that no lateral point is closest: speed only).
bool cylinderShortcut(const PieceShape& A, const gjk::CylinderShape& C, const gjk::Options& opt,
                      const Eigen::Vector3d& dir0, const Eigen::Vector3d* warm, int n_warm, bool try_axis,
                      gjk::SignedResult& r) {
  const Eigen::Vector3d axis = C.R.col(2);
  {
    const double side = (A.center() - C.p).dot(axis) >= 0.0 ? 1.0 : -1.0;
    const Eigen::Vector3d up = side * axis;  // outward normal of the cap facing A
    Eigen::Vector3d p;
    const int id = A.support(-up, p);
    const Eigen::Vector3d rel = p - C.p;
    const double z = rel.dot(up) - C.half_height;
    if (z > 0.0 && std::isfinite(z)) {
      const Eigen::Vector3d radial = rel - rel.dot(up) * up;
      if (radial.norm() <= C.radius) {
        r = gjk::SignedResult();
        r.distance = z;
        r.trusted = true;
        r.point_a = p;
        r.point_b = p - z * up;
        r.normal = -up;
        r.gjk_status = gjk::Status::Separated;
        r.size = 1;
        r.id_a[0] = id;
        r.lambda[0] = 1.0;
        r.bounded = z > opt.stop_above;
        r.warm_size = 1;
        r.warm[0] = -up;
        return true;
      }
    }
  }
  if (!try_axis) return false;
  const gjk::SegmentShape S{C.p - C.half_height * axis, C.p + C.half_height * axis};
  gjk::Options o = opt;
  o.stop_above = opt.stop_above + C.radius;
  const gjk::Result g = gjk::distance(A, S, dir0, o, warm, n_warm);
  if (g.status != gjk::Status::Separated || !(g.upper > C.radius) || !g.point_a.allFinite() ||
      !g.point_b.allFinite())
    return false;
  const Eigen::Vector3d q = g.point_b - C.radius * g.normal;
  if (!g.bounded) {
    const Eigen::Vector3d rel = q - C.p;
    const double z = rel.dot(axis);
    // q is on the lateral surface when the axis witness is inside the segment: its radial distance is the radius up
    // to rounding, so the radial test allows 1e-12 relative (q is then within ~1e-14 m of the cylinder).
    if (!(std::abs(z) <= C.half_height) || !((rel - z * axis).norm() <= C.radius * (1.0 + 1e-12))) return false;
  }
  r = gjk::SignedResult();
  r.distance = g.distance - C.radius;
  r.trusted = true;
  r.point_a = g.point_a;
  r.point_b = q;
  r.normal = g.normal;
  r.gjk_status = gjk::Status::Separated;
  r.iterations = g.iterations;
  r.size = g.size;
  for (int i = 0; i < 4; ++i) r.id_a[i] = g.id_a[i], r.lambda[i] = g.lambda[i];
  r.bounded = g.bounded;
  r.warm_size = g.size;
  for (int i = 0; i < g.size; ++i) r.warm[i] = g.dirs[i];
  return true;
}
}  // namespace

void DistanceEvaluator::narrow(const RobotModel& model, KinematicsData& data, int piece, const PartShape& B,
                               const Eigen::Vector3d& velocity, int obstacle, int part, bool gradient, Chart chart,
                               const Eigen::Vector3d* hint, double stop_above, const std::vector<Obstacle>& obstacles,
                               PairDistance& out) const {
  // Warm start: the pair's cached final simplex; else the caller's hint (allPairs: toward the part's closest point
  // to the piece's centre, in closed form); else, if `out` holds this same pair's previous narrow-phase result, its
  // normal; else for a cylinder the chord-to-axis direction; else the centres.
  Impl::Warm* wm = options_.warm_start ? &impl_->warmEntry(obstacles, piece, obstacle, part) : nullptr;
  const bool warm = options_.warm_start && out.piece == piece && out.obstacle == obstacle && out.part == part &&
                    !out.culled && out.trusted && out.distance > 0.0;
  const bool simplex = wm && wm->n > 0;
  Eigen::Vector3d cylinder_dir;
  bool axis_interior = true;  // the axis point closest to the piece's chord is inside the axis segment
  if (!simplex && B.type == ShapeType::Cylinder) {
    // A cylinder's curved rim makes GJK from the centres take ~10 iterations. A better first direction (used only
    // without a warm start): between the closest points of the piece's chord and the cylinder's axis segment. Where
    // that axis point is an end of the segment, a cap or a rim faces the piece: the axis shortcut (which needs the
    // lateral surface closest) is not tried.
    const BodyPiece& bp = impl_->cover.piece(piece);
    const Eigen::Vector3d ax = B.cylinder.R.col(2) * B.cylinder.half_height;
    double t_axis = 0.5;
    cylinder_dir = segmentSegmentDirection(bp.cs[0].c, bp.cs[1].c, B.cylinder.p - ax, B.cylinder.p + ax, &t_axis);
    axis_interior = t_axis > 0.0 && t_axis < 1.0;
    if (!warm && !hint && cylinder_dir.squaredNorm() > 1e-24) hint = &cylinder_dir;
  }
  const Eigen::Vector3d warm_dir = hint ? *hint : warm ? out.normal : Eigen::Vector3d::Zero();
  out.piece = piece;
  out.obstacle = obstacle;
  out.part = part;
  out.culled = false;
  if (gradient && out.gradient.size() != model.numJoints()) out.gradient.resize(model.numJoints());
  const PieceShape A = impl_->cover.shape(piece);
  gjk::Options opt = impl_->gopt;
  opt.stop_above = stop_above;
  gjk::SignedResult r;
  const Eigen::Vector3d dir0 = warm || hint ? warm_dir : Eigen::Vector3d(B.center() - A.center());
  // A cylinder pair first tries its shortcuts, unless its last query (warm) found the rims closest.
  const bool try_axis = B.type == ShapeType::Cylinder && (!simplex || wm->axis);
  const bool by_axis = try_axis && cylinderShortcut(A, B.cylinder, opt, dir0, simplex ? wm->dir : nullptr,
                                                  simplex ? wm->n : 0, axis_interior, r);
  opt.face_closure = opt.vertex_closure = B.type == ShapeType::Cylinder;
  if (!by_axis)
    r = gjk::signedDistance(A, 0.0, B, B.radius, opt, warm || hint ? &warm_dir : nullptr, simplex ? wm->dir : nullptr,
                            simplex ? wm->n : 0);
  if (wm) {
    wm->axis = by_axis;
    wm->n = std::min(r.warm_size, 3);
    for (int i = 0; i < wm->n; ++i) wm->dir[i] = r.warm[i];
  }
  out.segment = A.piece->segment;
  out.trusted = r.trusted;
  out.distance = r.distance;
  out.point_on_body = r.point_a;
  out.point_on_obstacle = r.point_b;
  out.normal = r.normal;
  if (r.bounded && r.trusted) {
    // Only a lower bound beyond the cut-off was needed (allPairs): reported like a broad-phase cull.
    out.culled = true;
    if (gradient) out.gradient.setZero();
    out.ddt = gradient ? r.normal.dot(velocity) : 0.0;
    return;
  }
  if (gradient) {
    impl_->gradient(model, data, piece, r, chart, out.gradient);
    out.ddt = r.normal.dot(velocity);
    if (!out.gradient.allFinite() || !std::isfinite(out.ddt)) {
      out.gradient.setZero();
      out.ddt = 0.0;
      out.trusted = false;
      out.distance = std::min(out.distance, 0.0);
    }
  } else {
    out.ddt = 0.0;
  }
}

namespace {
/// Distance [m] from point x (world) to a box, cylinder or capsule part `cp` placed at `F` (world), in closed form in
/// the part frame; 0 inside. Other types: 0 (no information; spheres and polytopes keep their bounding spheres).
/// Box and capsule: if `toward` is non-null, a first GJK direction from x toward the part (world): to the box's
/// closest point (zero inside the box), to the capsule axis's closest point.
double pointPartDistance(const ConvexPart& cp, const Frame& F, const Eigen::Vector3d& x,
                         Eigen::Vector3d* toward = nullptr) {
  const Eigen::Vector3d q = F.R.transpose() * (x - F.p);
  switch (cp.type) {
    case ShapeType::Box: {
      const Eigen::Vector3d out = (q.cwiseAbs() - 0.5 * cp.size).cwiseMax(0.0);
      if (toward) *toward = F.R * (-q.cwiseSign().cwiseProduct(out));
      return out.norm();
    }
    // Plain square roots, not std::hypot (a libm call, measurable here): the coordinates are metres, far from
    // overflow or underflow of their squares.
    case ShapeType::Cylinder: {
      const double dr = std::max(0.0, std::sqrt(q.x() * q.x() + q.y() * q.y()) - cp.radius);
      const double dz = std::max(0.0, std::abs(q.z()) - 0.5 * cp.height);
      return std::sqrt(dr * dr + dz * dz);
    }
    case ShapeType::Capsule: {
      const double z = q.z() - std::clamp(q.z(), -0.5 * cp.height, 0.5 * cp.height);
      if (toward) *toward = F.R * Eigen::Vector3d(-q.x(), -q.y(), -z);
      return std::max(0.0, std::sqrt(q.x() * q.x() + q.y() * q.y() + z * z) - cp.radius);
    }
    default: return 0.0;
  }
}
}  // namespace

void DistanceEvaluator::allPairs(const RobotModel& model, KinematicsData& data, const std::vector<Obstacle>& obstacles,
                                 double t, bool gradients, Chart chart, DistanceResult& out) const {
  size_t parts = 0;
  for (const auto& o : obstacles) parts += o.parts.size();
  const int np = numPieces();
  const size_t count = parts * static_cast<size_t>(np);
  if (out.pairs.size() != count) out.pairs.resize(count);
  out.min_distance = std::numeric_limits<double>::infinity();
  out.min_pair = -1;
  const double cutoff = options_.broad_phase_cutoff;
  // Per-obstacle data of this call (pose at t, bounding radius, velocity): buffers grow once, then are reused.
  auto& poses = impl_->obstacle_pose;
  auto& radii = impl_->obstacle_radius;
  auto& vel = impl_->obstacle_velocity;
  if (poses.size() < obstacles.size()) poses.resize(obstacles.size()), radii.resize(obstacles.size()), vel.resize(obstacles.size());
  // Per part: its world frame and bounding radius, once per call (they do not depend on the piece).
  auto& part_pose = impl_->part_pose;
  auto& part_radius = impl_->part_radius;
  if (part_pose.size() < parts) part_pose.resize(parts), part_radius.resize(parts);
  for (size_t o = 0, j = 0; o < obstacles.size(); ++o) {
    poses[o] = obstacles[o].poseAt(t);
    radii[o] = obstacles[o].boundingRadius();
    vel[o] = gradients ? obstacles[o].velocityAt(t) : Eigen::Vector3d::Zero();
    for (const ConvexPart& cp : obstacles[o].parts) {
      part_pose[j] = poses[o] * cp.pose;
      part_radius[j++] = cp.bounding_radius > 0.0 ? cp.bounding_radius : computePartBoundingRadius(cp);
    }
  }
  PartShape shape;
  size_t idx = 0;
  for (int pi = 0; pi < np; ++pi) {
    const BodyPiece& piece = impl_->cover.piece(pi);
    for (int oi = 0, j = 0; oi < static_cast<int>(obstacles.size()); ++oi) {
      const Obstacle& ob = obstacles[oi];
      const Frame& W = poses[oi];
      // Two lower bounds: bounding spheres, then the obstacle's bounding sphere against the piece's bounding
      // cylinder (pieceCylinderDistance()).
      double gap_o = (W.p - piece.sphere_c).norm() - piece.sphere_r - radii[oi];
      if (gap_o <= cutoff) gap_o = std::max(gap_o, pieceCylinderDistance(piece, W.p) - radii[oi]);
      for (int k = 0; k < static_cast<int>(ob.parts.size()); ++k, ++j) {
        PairDistance& pd = out.pairs[idx++];
        const ConvexPart& cp = ob.parts[k];
        const Frame& F = part_pose[j];  // the part in the world
        const Eigen::Vector3d& pc = F.p;
        const double rp = part_radius[j];
        double gap = gap_o;
        if (gap <= cutoff && ob.parts.size() > 1) {
          gap = (pc - piece.sphere_c).norm() - piece.sphere_r - rp;
          if (gap <= cutoff) gap = std::max(gap, pieceCylinderDistance(piece, pc) - rp);
        }
        // Third: the piece's bounding sphere against the part itself (closed forms; a box's or a cylinder's
        // bounding sphere is loose near its faces).
        Eigen::Vector3d toward = Eigen::Vector3d::Zero();
        if (gap <= cutoff && cp.type != ShapeType::Sphere && cp.type != ShapeType::Convex)
          gap = std::max(gap, pointPartDistance(cp, F, piece.sphere_c, &toward) - piece.sphere_r);
        // The pairs left go to GJK on the piece itself, stopped as soon as its lower bound exceeds the cut-off
        // (such a pair is culled with that bound). Measured: this is cheaper than first bounding them by the piece's
        // capsule (chord + R) against the part, which the pairs within the cut-off pay for nothing.
        if (gap > cutoff) {
          const Eigen::Vector3d dc = pc - piece.sphere_c;
          const double nc = dc.norm();
          const Eigen::Vector3d u = nc > 0.0 ? Eigen::Vector3d((1.0 / nc) * dc) : Eigen::Vector3d::UnitZ();
          pd.piece = pi;
          pd.segment = piece.segment;
          pd.obstacle = oi;
          pd.part = k;
          pd.culled = true;
          pd.trusted = true;
          pd.distance = gap;
          pd.normal = u;
          pd.point_on_body = piece.sphere_c + piece.sphere_r * u;
          pd.point_on_obstacle = pc - rp * u;
          if (gradients) {
            if (pd.gradient.size() != model.numJoints()) pd.gradient.resize(model.numJoints());
            pd.gradient.setZero();
          }
          pd.ddt = gradients ? u.dot(vel[oi]) : 0.0;
        } else {
          shape.set(cp, F);
          // A box's or capsule's closest point to the piece's centre gives GJK its first direction (fewer iterations
          // than from the centres), a sphere's centre its own; zero (the centre inside the part) gives none.
          if (cp.type == ShapeType::Sphere) toward = pc - piece.sphere_c;
          const bool hinted = toward.squaredNorm() > 1e-24;
          narrow(model, data, pi, shape, vel[oi], oi, k, gradients, chart, hinted ? &toward : nullptr,
                 cutoff + shape.radius, obstacles, pd);
        }
        if (pd.distance < out.min_distance) {
          out.min_distance = pd.distance;
          out.min_pair = static_cast<int>(idx - 1);
        }
      }
    }
  }
}

}  // namespace continuum_avoidance
