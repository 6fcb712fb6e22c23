#pragma once
/// \file gjk.h
/// \brief GJK separation distance between two convex sets given by support functions, on libccd's conventions, and
/// the penetration depth for the overlapping case: an allocation-free EPA (epa()) from GJK's final simplex, with
/// libccd's EPA / MPR as fallbacks.
///
/// libccd 2.1 has no separation-distance function, so the distance loop is here (Gilbert-Johnson-Keerthi with
/// Ericson's closest-point-on-simplex sub-algorithm and barycentric witnesses). A shape is any type with
///
///     int support(const Eigen::Vector3d& d, Eigen::Vector3d& out) const;  // a point maximising d . x; returns an id
///     Eigen::Vector3d center() const;                                     // a point inside (for MPR)
///
/// The id lets callers know which vertex of a polytope the witness is made of (the body-piece gradient uses it).
/// Radius-swept shapes are passed as their core (a sphere as its centre, a capsule as its segment) and the radius is
/// subtracted by the caller: this is exact and converges in a few iterations.
///
/// Robustness: an iteration cap; the distance returned is GJK's best LOWER bound (v . w / |v|), so stopping early
/// never over-estimates the distance; degenerate simplices (coincident or collinear points, flat tetrahedra) are
/// reduced to their best lower-dimensional face; no division by a vanishing quantity; nothing returned is NaN for
/// finite inputs. Not allocating, not thread-unsafe (no state).

#include <ccd/ccd.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

namespace continuum_avoidance {
namespace gjk {

/// \brief Options of one GJK query.
struct Options {
  int max_iterations = 64;   ///< iteration cap
  double tolerance = 1e-9;   ///< [m] stop when |v| - lower bound <= tolerance (or <= 1e-12 |v|)
  double touch = 1e-10;      ///< [m] |v| below this: the sets are treated as touching/overlapping (penetration path)
  double epa_tolerance = 1e-6;  ///< [m] accuracy of the penetration depth (epa(): an upper bound within this)
  /// [m] stop as soon as GJK's lower bound of the (core) distance exceeds this: for callers that only need a lower
  /// bound beyond a cut-off. The result is then Separated with `bounded` set (distance: that lower bound, not the
  /// converged distance). Infinite (the default): never.
  double stop_above = std::numeric_limits<double>::infinity();
  /// Face closure, for a curved B (a cylinder): whenever the simplex's A side is a triangle of three distinct
  /// support points of A, also test the triangle's plane normal u (toward B): with b = B's support against u and p
  /// its projection onto the triangle, if p lies in the triangle, |b - p| is an upper bound (p in A, b in B) and
  /// min_B u.x - max_A u.x a lower bound, and GJK stops when they meet within the tolerance (face-to-curve contacts
  /// then take a few iterations instead of a slow approach along the curve). Two support calls per new triangle.
  bool face_closure = false;
  /// Vertex closure, the same for a simplex whose A side is one vertex a, if B has closestPoint() (a cylinder):
  /// with q = B's closest point to a and u = (q - a) / |q - a|, |q - a| is an upper bound and
  /// min_B u.x - max_A u.x a lower bound; GJK stops when they meet within the tolerance.
  bool vertex_closure = false;
};

/// \brief Outcome of gjk::distance().
enum class Status {
  Separated,     ///< converged; distance > touch
  Overlapping,   ///< the origin is inside the Minkowski difference, or within `touch` of it
  NotConverged   ///< iteration cap or numerical stall with a gap above 1e-6 m: the distance is only a lower bound
};

/// \brief Name of a status ("separated", ...).
inline const char* statusName(Status s) {
  return s == Status::Separated ? "separated" : s == Status::Overlapping ? "overlapping" : "not_converged";
}

/// \brief Result of a GJK distance query between A and B.
struct Result {
  Status status = Status::NotConverged;
  double distance = 0.0;  ///< [m] best lower bound of the distance (>= 0); 0 when overlapping
  double upper = 0.0;     ///< [m] |v|, the distance between the two witness points (an upper bound)
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero();  ///< witness on A
  Eigen::Vector3d point_b = Eigen::Vector3d::Zero();  ///< witness on B
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, from A toward B (v / |v|)
  int iterations = 0;
  int size = 0;            ///< number of simplex vertices the witnesses are made of
  int id_a[4] = {0, 0, 0, 0};  ///< support ids (of A) of those vertices
  double lambda[4] = {0, 0, 0, 0};  ///< their barycentric weights (sum 1): point_a = sum lambda_i a_i
  bool bounded = false;    ///< Separated early: the lower bound exceeded Options::stop_above (distance > it)
  /// Separated: the search direction (from A toward B) each of the `size` witness vertices was found in (a
  /// support point of A along it, of B against it). Passed back as `warm` to the next query of the same, slightly
  /// moved pair, they rebuild the final simplex from fresh support points.
  Eigen::Vector3d dirs[4];
  bool enclosing = false;  ///< Overlapping with a non-degenerate tetrahedron of B - A points containing the origin
  int simplex_size = 0;    ///< Overlapping: number of B - A points in `tetra` (4 if `enclosing`)
  Eigen::Vector3d tetra[4];  ///< Overlapping: the final simplex (w = b - a), the start of epa()
};

namespace detail {

/// Whether shape S has `bool closestPoint(const Eigen::Vector3d& x, Eigen::Vector3d& q) const` (Options::
/// vertex_closure).
template <class S, class = void>
struct HasClosestPoint : std::false_type {};
template <class S>
struct HasClosestPoint<S, std::void_t<decltype(std::declval<const S&>().closestPoint(
                              std::declval<const Eigen::Vector3d&>(), std::declval<Eigen::Vector3d&>()))>>
    : std::true_type {};

struct Vertex {
  Eigen::Vector3d w, a, b;  // w = b - a
  Eigen::Vector3d d;        // search direction: a = A.support(d), b = B.support(-d)
  int ia;
};

/// A sub-simplex: which vertex slots (of a fixed store) and their barycentric weights.
struct Sub {
  int n = 0;
  int idx[4] = {0, 0, 0, 0};
  double lambda[4] = {0, 0, 0, 0};
};

inline Eigen::Vector3d pointOf(const Vertex* V, const Sub& s) {
  Eigen::Vector3d p = s.lambda[0] * V[s.idx[0]].w;
  for (int i = 1; i < s.n; ++i) p += s.lambda[i] * V[s.idx[i]].w;
  return p;
}

/// Closest point to the origin on the segment (V[i], V[j]).
inline void closestSegment(const Vertex* V, int i, int j, Sub& out) {
  const Eigen::Vector3d& p0 = V[i].w;
  const Eigen::Vector3d d = V[j].w - p0;
  const double dd = d.squaredNorm();
  const double t = dd > 0.0 ? -p0.dot(d) / dd : 0.0;
  if (t <= 0.0 || !(dd > 0.0)) {
    out.n = 1, out.idx[0] = i, out.lambda[0] = 1.0;
  } else if (t >= 1.0) {
    out.n = 1, out.idx[0] = j, out.lambda[0] = 1.0;
  } else {
    out.n = 2, out.idx[0] = i, out.idx[1] = j, out.lambda[0] = 1.0 - t, out.lambda[1] = t;
  }
}

/// Closest point to the origin on triangle (V[i], V[j], V[k]) (Ericson, Real-Time Collision Detection, 5.1.5).
inline void closestTriangle(const Vertex* V, int i, int j, int k, Sub& out) {
  const Eigen::Vector3d& a = V[i].w;
  const Eigen::Vector3d& b = V[j].w;
  const Eigen::Vector3d& c = V[k].w;
  const Eigen::Vector3d ab = b - a, ac = c - a;
  const double d1 = -ab.dot(a), d2 = -ac.dot(a);
  if (d1 <= 0.0 && d2 <= 0.0) {
    out.n = 1, out.idx[0] = i, out.lambda[0] = 1.0;
    return;
  }
  const double d3 = -ab.dot(b), d4 = -ac.dot(b);
  if (d3 >= 0.0 && d4 <= d3) {
    out.n = 1, out.idx[0] = j, out.lambda[0] = 1.0;
    return;
  }
  const double d5 = -ab.dot(c), d6 = -ac.dot(c);
  if (d6 >= 0.0 && d5 <= d6) {
    out.n = 1, out.idx[0] = k, out.lambda[0] = 1.0;
    return;
  }
  const double vc = d1 * d4 - d3 * d2;
  const double vb = d5 * d2 - d1 * d6;
  const double va = d3 * d6 - d5 * d4;
  const double denom = va + vb + vc;  // = |ab x ac|^2
  const double scale = ab.squaredNorm() * ac.squaredNorm();
  if (!(denom > 1e-14 * scale) || !(scale > 0.0)) {
    // Degenerate (collinear or coincident points): best of the three edges.
    Sub s1, s2, s3;
    closestSegment(V, i, j, s1);
    closestSegment(V, i, k, s2);
    closestSegment(V, j, k, s3);
    const double n1 = pointOf(V, s1).squaredNorm(), n2 = pointOf(V, s2).squaredNorm(), n3 = pointOf(V, s3).squaredNorm();
    out = n1 <= n2 && n1 <= n3 ? s1 : (n2 <= n3 ? s2 : s3);
    return;
  }
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double t = d1 / (d1 - d3);
    out.n = 2, out.idx[0] = i, out.idx[1] = j, out.lambda[0] = 1.0 - t, out.lambda[1] = t;
    return;
  }
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double t = d2 / (d2 - d6);
    out.n = 2, out.idx[0] = i, out.idx[1] = k, out.lambda[0] = 1.0 - t, out.lambda[1] = t;
    return;
  }
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    out.n = 2, out.idx[0] = j, out.idx[1] = k, out.lambda[0] = 1.0 - t, out.lambda[1] = t;
    return;
  }
  const double v = vb / denom, w = vc / denom;
  out.n = 3, out.idx[0] = i, out.idx[1] = j, out.idx[2] = k;
  out.lambda[0] = 1.0 - v - w, out.lambda[1] = v, out.lambda[2] = w;
}

/// Closest point to the origin on the tetrahedron of slots s[0..3]; returns false if the origin is inside.
inline bool closestTetrahedron(const Vertex* V, const int* s, Sub& out) {
  static const int faces[4][4] = {{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {1, 3, 2, 0}};
  const Eigen::Vector3d& w0 = V[s[0]].w;
  const double vol = (V[s[1]].w - w0).cross(V[s[2]].w - w0).dot(V[s[3]].w - w0);
  double scale = 0.0;
  for (int i = 1; i < 4; ++i) scale = std::max(scale, (V[s[i]].w - w0).squaredNorm());
  const bool degenerate = !(std::abs(vol) > 1e-12 * scale * std::sqrt(scale));
  double best = std::numeric_limits<double>::infinity();
  bool any = false;
  for (const auto& f : faces) {
    const Eigen::Vector3d &a = V[s[f[0]]].w, &b = V[s[f[1]]].w, &c = V[s[f[2]]].w, &d = V[s[f[3]]].w;
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double sp = -n.dot(a), sd = n.dot(d - a);
    if (!degenerate && !(sp * sd < 0.0)) continue;  // origin on the same side as d: not this face
    Sub t;
    closestTriangle(V, s[f[0]], s[f[1]], s[f[2]], t);
    const double dist = pointOf(V, t).squaredNorm();
    any = true;
    if (dist < best) best = dist, out = t;
  }
  return any;
}

}  // namespace detail

/// \brief GJK distance between convex shapes A and B. `dir0` is a first search direction from A toward B (e.g.
/// center_b - center_a; any non-zero vector works).
///
/// Warm start: `warm` (optional, `n_warm` <= 3 directions from A toward B, e.g. a previous Result::dirs of the same
/// pair) replaces `dir0`: the first simplex is made of the support points of B - A along those directions (fresh
/// support points of the current shapes, so GJK's invariants hold whatever the directions are), and each of them
/// also gives a lower bound (d . w / |d|). The result is the same as a cold start's up to the tolerance; only the
/// iteration count changes.
template <class ShapeA, class ShapeB>
Result distance(const ShapeA& A, const ShapeB& B, const Eigen::Vector3d& dir0, const Options& opt,
                const Eigen::Vector3d* warm = nullptr, int n_warm = 0) {
  using detail::Sub;
  using detail::Vertex;
  Result res;
  Vertex V[4];  // vertex store; `cur` says which slots form the current simplex
  Sub cur;
  double lower = 0.0;
  int n0 = 0;
  for (int i = 0; warm && i < std::min(n_warm, 3); ++i) {
    const double dd = warm[i].squaredNorm();
    if (!(dd > 0.0) || !warm[i].allFinite()) continue;
    Vertex& x = V[n0++];
    x.d = warm[i];
    x.ia = A.support(x.d, x.a);
    B.support(-x.d, x.b);
    x.w = x.b - x.a;
    lower = std::max(lower, x.d.dot(x.w) / std::sqrt(dd));
  }
  if (n0 == 0) {
    Eigen::Vector3d d = dir0;
    if (!(d.squaredNorm() > 0.0) || !d.allFinite()) d = Eigen::Vector3d::UnitX();
    V[0].d = d;
    V[0].ia = A.support(d, V[0].a);
    B.support(-d, V[0].b);
    V[0].w = V[0].b - V[0].a;
    n0 = 1;
  }
  if (n0 == 1) cur.n = 1, cur.idx[0] = 0, cur.lambda[0] = 1.0;
  else if (n0 == 2) detail::closestSegment(V, 0, 1, cur);
  else detail::closestTriangle(V, 0, 1, 2, cur);
  Eigen::Vector3d v = detail::pointOf(V, cur);
  double vv = v.squaredNorm();
  bool converged = false, overlap = false, bounded = lower > opt.stop_above && lower > 0.0;
  bool closed = false;  // face closure (Options::face_closure) succeeded: witnesses closed_a / closed_b
  int tried[3] = {-1, -1, -1}, tried_vertex = -1;
  Eigen::Vector3d closed_a = Eigen::Vector3d::Zero(), closed_b = closed_a, closed_normal = closed_a;
  double closed_upper = 0.0;
  if (n0 > 1 && vv > opt.touch * opt.touch) {
    const double vn = std::sqrt(vv);
    if (vn - lower <= opt.tolerance || vn - lower <= 1e-12 * vn) converged = true;
  }
  int it = 0;
  for (; it < opt.max_iterations && !bounded && !converged; ++it) {
    if (!(vv > opt.touch * opt.touch)) {
      overlap = true;
      break;
    }
    const double vn = std::sqrt(vv);
    // A free slot for the new support point.
    int slot = 0;
    for (bool used = true; used; ++slot) {
      used = false;
      for (int i = 0; i < cur.n; ++i) used = used || cur.idx[i] == slot;
      if (!used) break;
    }
    Vertex& w = V[slot];
    w.d = v;
    w.ia = A.support(v, w.a);
    B.support(-v, w.b);
    w.w = w.b - w.a;
    lower = std::max(lower, v.dot(w.w) / vn);
    if (vn - lower <= opt.tolerance || vn - lower <= 1e-12 * vn) {
      converged = true;
      break;
    }
    if (lower > opt.stop_above && lower > 0.0) {
      bounded = true;
      break;
    }
    bool duplicate = false;
    for (int i = 0; i < cur.n; ++i) duplicate = duplicate || (V[cur.idx[i]].w - w.w).squaredNorm() <= 1e-28;
    if (duplicate) break;  // no new support point: GJK cannot progress
    Sub next;
    switch (cur.n) {
      case 1: detail::closestSegment(V, slot, cur.idx[0], next); break;
      case 2: detail::closestTriangle(V, slot, cur.idx[0], cur.idx[1], next); break;
      default: {
        const int s4[4] = {cur.idx[0], cur.idx[1], cur.idx[2], slot};
        if (!detail::closestTetrahedron(V, s4, next)) {
          overlap = true;
          cur.n = 4;
          for (int i = 0; i < 4; ++i) cur.idx[i] = s4[i], cur.lambda[i] = 0.25;
          res.enclosing = true;
        }
      }
    }
    if (overlap) break;
    const Eigen::Vector3d vnew = detail::pointOf(V, next);
    const double vvnew = vnew.squaredNorm();
    if (!(vvnew < vv)) break;  // no decrease (rounding): keep the previous simplex
    cur = next;
    v = vnew;
    vv = vvnew;
    if constexpr (detail::HasClosestPoint<ShapeB>::value) {
      bool one = opt.vertex_closure && V[cur.idx[0]].ia != tried_vertex;
      for (int i = 1; one && i < cur.n; ++i) one = V[cur.idx[i]].ia == V[cur.idx[0]].ia;
      Eigen::Vector3d q;
      if (one && B.closestPoint(V[cur.idx[0]].a, q)) {
        tried_vertex = V[cur.idx[0]].ia;
        const Eigen::Vector3d& a = V[cur.idx[0]].a;
        const double up = (q - a).norm();
        if (up > 0.0) {
          const Eigen::Vector3d u = (q - a) / up;
          Eigen::Vector3d sa, sb;
          A.support(u, sa);
          B.support(-u, sb);
          const double lo = u.dot(sb) - u.dot(sa);
          if (lo > 0.0 && up - lo <= std::max(opt.tolerance, 1e-12 * up)) {
            closed = true;
            closed_a = a;
            closed_b = q;
            closed_upper = up;
            closed_normal = u;
            lower = std::max(lower, lo);
            const int slot0 = cur.idx[0];
            cur.n = 1, cur.idx[0] = slot0, cur.lambda[0] = 1.0;
            converged = true;
            break;
          }
        }
      }
    }
    if (opt.face_closure && cur.n == 3) {
      const Vertex &x0 = V[cur.idx[0]], &x1 = V[cur.idx[1]], &x2 = V[cur.idx[2]];
      const int key[3] = {x0.ia, x1.ia, x2.ia};
      if (key[0] != key[1] && key[0] != key[2] && key[1] != key[2] &&
          !(key[0] == tried[0] && key[1] == tried[1] && key[2] == tried[2])) {
        for (int i = 0; i < 3; ++i) tried[i] = key[i];
        const Eigen::Vector3d e1 = x1.a - x0.a, e2 = x2.a - x0.a;
        Eigen::Vector3d u = e1.cross(e2);
        const double len = u.norm();
        if (len > 1e-12 * std::max(e1.squaredNorm(), e2.squaredNorm())) {
          u /= len;
          if (u.dot(v) < 0.0) u = -u;
          Eigen::Vector3d sa, sb;
          A.support(u, sa);
          B.support(-u, sb);
          const double lo = u.dot(sb) - u.dot(sa);
          // Barycentric coordinates of sb's projection onto the triangle's plane.
          const Eigen::Vector3d r = sb - x0.a;
          const double d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2), r1 = r.dot(e1), r2 = r.dot(e2);
          const double den = d11 * d22 - d12 * d12;
          if (den > 0.0) {
            const double l1 = (d22 * r1 - d12 * r2) / den, l2 = (d11 * r2 - d12 * r1) / den, l0 = 1.0 - l1 - l2;
            if (l0 >= 0.0 && l1 >= 0.0 && l2 >= 0.0) {
              const Eigen::Vector3d pa = l0 * x0.a + l1 * x1.a + l2 * x2.a;
              const double up = (sb - pa).norm();
              if (lo > 0.0 && up - lo <= std::max(opt.tolerance, 1e-12 * up)) {
                closed = true;
                closed_a = pa;
                closed_b = sb;
                closed_upper = up;
                closed_normal = u;
                lower = std::max(lower, lo);
                cur.lambda[0] = l0, cur.lambda[1] = l1, cur.lambda[2] = l2;
                converged = true;
                break;
              }
            }
          }
        }
      }
    }
  }
  res.iterations = it;
  res.size = cur.n;
  res.point_a.setZero();
  res.point_b.setZero();
  for (int i = 0; i < cur.n; ++i) {
    const Vertex& x = V[cur.idx[i]];
    res.point_a += cur.lambda[i] * x.a;
    res.point_b += cur.lambda[i] * x.b;
    res.id_a[i] = x.ia;
    res.lambda[i] = cur.lambda[i];
    res.dirs[i] = x.d;
  }
  if (overlap) {
    res.simplex_size = cur.n;
    for (int i = 0; i < cur.n; ++i) res.tetra[i] = V[cur.idx[i]].w;
    res.status = Status::Overlapping;
    res.distance = 0.0;
    res.upper = std::sqrt(std::max(vv, 0.0));
    if (vv > 0.0) res.normal = v / res.upper;
    return res;
  }
  res.upper = std::sqrt(vv);
  res.normal = v / res.upper;
  if (closed) {
    res.point_a = closed_a;
    res.point_b = closed_b;
    res.upper = closed_upper;
    res.normal = closed_normal;
  }
  res.distance = std::min(std::max(lower, 0.0), res.upper);
  res.bounded = bounded && !converged;
  res.status = converged || bounded || res.upper - res.distance <= 1e-6 ? Status::Separated : Status::NotConverged;
  return res;
}

// ------------------------------------------------------------------------------------------------------------------
// Penetration through libccd (EPA, then MPR as fallback)
// ------------------------------------------------------------------------------------------------------------------
namespace detail {
template <class S>
void ccdSupport(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const Eigen::Vector3d d(dir->v[0], dir->v[1], dir->v[2]);
  Eigen::Vector3d p;
  static_cast<const S*>(obj)->support(d, p);
  out->v[0] = p.x(), out->v[1] = p.y(), out->v[2] = p.z();
}
template <class S>
void ccdCenter(const void* obj, ccd_vec3_t* out) {
  const Eigen::Vector3d c = static_cast<const S*>(obj)->center();
  out->v[0] = c.x(), out->v[1] = c.y(), out->v[2] = c.z();
}
}  // namespace detail

/// \brief Which routine produced a penetration result: the core's EPA (epa()), libccd's GJK+EPA, libccd's MPR.
enum class PenetrationMethod { None, EPA, MPR, LibccdEPA };

/// \brief Options of epa().
struct EpaOptions {
  double tolerance = 1e-6;  ///< [m] stop when (support along the nearest face normal) - (face distance) <= this
  int max_iterations = 96;  ///< expansions (each adds one vertex); exceeded: epa() fails (the caller falls back)
};

/// \brief Expanding Polytope Algorithm on B - A from a tetrahedron of B - A points enclosing the origin (as left by
/// distance()). Fixed-size storage (no allocation). The polytope is inside B - A, so its nearest face distance is a
/// LOWER bound of the penetration depth and the support value h(u) = max over B - A of u . x along any unit u is an
/// UPPER bound; the depth returned is the smallest such upper bound seen (conservative: never under-estimates a
/// penetration) and is within `tolerance` of the true depth. `normal` is the unit direction from A toward B (B
/// translated by depth * normal touches A). Returns false (outputs untouched) on a degenerate polytope, storage
/// exhaustion or the iteration cap: the caller then uses libccd.
template <class ShapeA, class ShapeB>
bool epa(const ShapeA& A, const ShapeB& B, const Eigen::Vector3d* tetra, const EpaOptions& opt, double& depth,
         Eigen::Vector3d& normal) {
  constexpr int kMaxV = 128, kMaxF = 2 * kMaxV, kMaxE = 3 * kMaxV;
  struct Face {
    int v[3];
    Eigen::Vector3d n;  // outward unit normal
    double d;           // n . v0: the origin's distance to the face plane
    bool alive;
  };
  Eigen::Vector3d V[kMaxV];
  Face F[kMaxF];
  int nv = 4, nf = 0;
  for (int i = 0; i < 4; ++i) V[i] = tetra[i];
  const Eigen::Vector3d centre = 0.25 * (V[0] + V[1] + V[2] + V[3]);
  double scale = 0.0;
  for (int i = 0; i < 4; ++i) scale = std::max(scale, (V[i] - centre).norm());
  if (!(scale > 0.0) || !std::isfinite(scale)) return false;
  if (!(std::abs((V[1] - V[0]).cross(V[2] - V[0]).dot(V[3] - V[0])) > 1e-9 * scale * scale * scale)) return false;
  // A face (a, b, c) oriented away from `centre` (inside the polytope at every step).
  auto makeFace = [&](int a, int b, int c) -> bool {
    if (nf >= kMaxF) return false;
    Eigen::Vector3d n = (V[b] - V[a]).cross(V[c] - V[a]);
    const double len = n.norm();
    if (!(len > 1e-14 * scale * scale)) return false;  // sliver: numerically meaningless normal
    n /= len;
    Face& f = F[nf++];
    f.v[0] = a, f.v[1] = b, f.v[2] = c;
    if (n.dot(V[a] - centre) < 0.0) n = -n, f.v[1] = c, f.v[2] = b;
    f.n = n;
    f.d = n.dot(V[a]);
    f.alive = true;
    // The origin must be inside (up to GJK's touch distance: a start simplex through the origin). If it is
    // slightly outside, the stop test stays sound: the returned h is an upper bound, and h - dmin <= tol with
    // dmin < 0 means h < tol.
    return f.d > -1e-9 * scale;
  };
  if (!makeFace(0, 1, 2) || !makeFace(0, 3, 1) || !makeFace(0, 2, 3) || !makeFace(1, 3, 2)) return false;
  double best_h = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_u = Eigen::Vector3d::UnitZ();
  int edges[kMaxE][2];
  for (int it = 0; it < opt.max_iterations; ++it) {
    int fi = -1;
    double dmin = std::numeric_limits<double>::infinity();
    for (int i = 0; i < nf; ++i)
      if (F[i].alive && F[i].d < dmin) dmin = F[i].d, fi = i;
    if (fi < 0) return false;
    const Eigen::Vector3d u = F[fi].n;
    Eigen::Vector3d sa, sb;
    A.support(-u, sa);
    B.support(u, sb);
    const Eigen::Vector3d w = sb - sa;
    const double h = u.dot(w);
    if (!std::isfinite(h)) return false;
    if (h < best_h) best_h = h, best_u = u;
    if (h - dmin <= opt.tolerance) {
      depth = std::max(best_h, 0.0);
      normal = -best_u;
      return true;
    }
    if (nv >= kMaxV) return false;
    const int wi = nv;
    V[nv++] = w;
    // Faces that see w go; the boundary of their union (the horizon) is coned to w.
    int ne = 0;
    for (int i = 0; i < nf; ++i) {
      Face& f = F[i];
      if (!f.alive || !(f.n.dot(w - V[f.v[0]]) > 1e-14 * scale)) continue;
      f.alive = false;
      for (int e = 0; e < 3; ++e) {
        const int a = f.v[e], b = f.v[(e + 1) % 3];
        int found = -1;
        for (int j = 0; j < ne; ++j)
          if (edges[j][0] == b && edges[j][1] == a) {
            found = j;
            break;
          }
        if (found >= 0) {
          edges[found][0] = edges[ne - 1][0], edges[found][1] = edges[ne - 1][1];
          --ne;
        } else {
          if (ne >= kMaxE) return false;
          edges[ne][0] = a, edges[ne][1] = b;
          ++ne;
        }
      }
    }
    if (F[fi].alive || ne < 3) return false;  // the nearest face must see its own support point
    // Reclaim dead face slots before adding the cone.
    int k = 0;
    for (int i = 0; i < nf; ++i)
      if (F[i].alive) F[k++] = F[i];
    nf = k;
    for (int j = 0; j < ne; ++j)
      if (!makeFace(edges[j][0], edges[j][1], wi)) return false;
  }
  return false;
}

/// \brief Completes GJK's final simplex (1-3 points of B - A with the origin on or within `touch` of it) to a
/// tetrahedron for epa(), with support points of B - A in directions that raise its dimension. Returns false if
/// B - A is (numerically) flat in every direction tried (epa() is then skipped and libccd used).
template <class ShapeA, class ShapeB>
bool completeSimplex(const ShapeA& A, const ShapeB& B, Eigen::Vector3d* w, int n) {
  if (n < 1 || n > 4) return false;
  auto sup = [&](const Eigen::Vector3d& u) {
    Eigen::Vector3d sa, sb;
    A.support(-u, sa);
    B.support(u, sb);
    return Eigen::Vector3d(sb - sa);
  };
  double scale = 0.0;
  for (int i = 0; i < n; ++i) scale = std::max(scale, w[i].norm());
  const double eps = 1e-9 * std::max(scale, 1e-3);
  if (n == 1) {
    for (int a = 0; a < 6 && n == 1; ++a) {
      Eigen::Vector3d u = Eigen::Vector3d::Zero();
      u[a / 2] = a % 2 ? -1.0 : 1.0;
      const Eigen::Vector3d x = sup(u);
      if ((x - w[0]).norm() > eps) w[n++] = x;
    }
    if (n == 1) return false;
  }
  if (n == 2) {
    const Eigen::Vector3d e = (w[1] - w[0]).normalized();
    int a = 0;
    for (int i = 1; i < 3; ++i) if (std::abs(e[i]) < std::abs(e[a])) a = i;
    const Eigen::Vector3d u = e.cross(Eigen::Vector3d::Unit(a)).normalized();
    for (const Eigen::Vector3d& dir : {u, Eigen::Vector3d(-u), Eigen::Vector3d(e.cross(u)), Eigen::Vector3d(-e.cross(u))}) {
      const Eigen::Vector3d x = sup(dir);
      if ((x - w[0]).cross(e).norm() > eps) {
        w[n++] = x;
        break;
      }
    }
    if (n == 2) return false;
  }
  if (n == 3) {
    const Eigen::Vector3d nt = (w[1] - w[0]).cross(w[2] - w[0]);
    const double len = nt.norm();
    if (!(len > 0.0)) return false;
    const Eigen::Vector3d u = nt / len;
    for (const Eigen::Vector3d& dir : {u, Eigen::Vector3d(-u)}) {
      const Eigen::Vector3d x = sup(dir);
      if (std::abs(u.dot(x - w[0])) > eps) {
        w[n++] = x;
        break;
      }
    }
    if (n == 3) return false;
  }
  return true;
}

/// \brief Penetration of B into A: depth >= 0 and the unit direction to translate B by (depth * dir) to separate
/// them (i.e. the normal from A toward B). Tries libccd's GJK+EPA, then MPR. Returns the method that succeeded with
/// a finite answer, or None (depth and dir are then untouched).
template <class ShapeA, class ShapeB>
PenetrationMethod penetration(const ShapeA& A, const ShapeB& B, int max_iterations, double tolerance, double& depth,
                              Eigen::Vector3d& dir) {
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = &detail::ccdSupport<ShapeA>;
  ccd.support2 = &detail::ccdSupport<ShapeB>;
  ccd.center1 = &detail::ccdCenter<ShapeA>;
  ccd.center2 = &detail::ccdCenter<ShapeB>;
  ccd.max_iterations = static_cast<unsigned long>(std::max(max_iterations, 1));
  ccd.epa_tolerance = tolerance;
  ccd.mpr_tolerance = tolerance;
  ccd.dist_tolerance = tolerance;
  ccd_real_t dep = 0;
  ccd_vec3_t d, pos, sep;
  auto ok = [&]() {
    const Eigen::Vector3d e(d.v[0], d.v[1], d.v[2]);
    const double n = e.norm();
    if (!std::isfinite(dep) || dep < 0.0 || !e.allFinite() || !(n > 0.5) || !(n < 1.5)) return false;
    depth = dep;
    dir = e / n;
    return true;
  };
  // ccdGJKSeparate is ccdGJKPenetration without the contact position (a median over the polytope's vertices
  // that sorts and allocates); its separation vector is depth * direction.
  if (ccdGJKSeparate(&A, &B, &ccd, &sep) == 0) {
    dep = std::sqrt(sep.v[0] * sep.v[0] + sep.v[1] * sep.v[1] + sep.v[2] * sep.v[2]);
    if (dep > 0.0) {
      for (int i = 0; i < 3; ++i) d.v[i] = sep.v[i] / dep;
      if (ok()) return PenetrationMethod::LibccdEPA;
    }
  }
  if (ccdMPRPenetration(&A, &B, &ccd, &dep, &d, &pos) == 0 && ok()) return PenetrationMethod::MPR;
  return PenetrationMethod::None;
}

/// \brief Signed distance between two core + radius shapes, with witnesses (see signedDistance()).
struct SignedResult {
  double distance = 0.0;  ///< [m] signed: > 0 separation, < 0 penetration depth (radii included)
  bool trusted = true;    ///< false: GJK did not converge or EPA/MPR failed; then distance <= 0
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero();  ///< witness on A (swept surface), world
  Eigen::Vector3d point_b = Eigen::Vector3d::Zero();  ///< witness on B (swept surface), world
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, from A toward B
  Status gjk_status = Status::NotConverged;
  PenetrationMethod penetration = PenetrationMethod::None;
  int iterations = 0;
  int size = 0;            ///< support points of A the witness on A's core is a convex combination of
  int id_a[4] = {0, 0, 0, 0};
  double lambda[4] = {0, 0, 0, 0};
  bool bounded = false;    ///< separated, stopped once the distance exceeded the cut-off (see Options::stop_above)
  int warm_size = 0;       ///< separated: number of GJK search directions in `warm` (0 otherwise)
  Eigen::Vector3d warm[4];  ///< separated: Result::dirs, a warm start for the next query of the pair
};

/// \brief Signed distance between A (+ radius ra) and B (+ radius rb): GJK on the cores, the radii subtracted
/// (exact: the signed distance of a shape swept by a ball is the core's minus the radius); overlapping cores go to
/// libccd's EPA, then MPR. Every output is finite for finite inputs; an untrusted result has distance <= 0.
/// `warm_direction` (optional) is a first search direction from A toward B, e.g. the pair's previous normal;
/// `warm_simplex` (optional, `n_warm` directions, e.g. a previous SignedResult::warm of the pair) takes precedence
/// (see distance()). Neither changes the result beyond GJK's tolerance. `opt.stop_above` applies to the cores
/// (subtract nothing: compare it with the core distance, i.e. the cut-off plus the radii).
template <class ShapeA, class ShapeB>
SignedResult signedDistance(const ShapeA& A, double ra, const ShapeB& B, double rb, const Options& opt,
                            const Eigen::Vector3d* warm_direction = nullptr,
                            const Eigen::Vector3d* warm_simplex = nullptr, int n_warm = 0) {
  SignedResult out;
  const Eigen::Vector3d ca = A.center(), cb = B.center();
  // A previous normal of the same pair (from A toward B) is a good first direction: GJK then starts next to the
  // closest points and converges in one or two iterations.
  const Result g = distance(A, B, warm_direction && warm_direction->allFinite() ? *warm_direction : Eigen::Vector3d(cb - ca), opt,
                            warm_simplex, n_warm);
  if (!ca.allFinite() || !cb.allFinite() || !g.point_a.allFinite() || !g.point_b.allFinite()) {
    // Non-finite shape data: never handed to libccd (its EPA does not terminate on NaN); reported as a contact.
    out.trusted = false;
    out.point_a = ca.allFinite() ? ca : Eigen::Vector3d::Zero();
    out.point_b = cb.allFinite() ? cb : Eigen::Vector3d::Zero();
    return out;
  }
  out.gjk_status = g.status;
  out.iterations = g.iterations;
  const double radii = ra + rb;
  if (g.status != Status::Overlapping) {
    out.normal = g.normal;
    out.distance = g.distance - radii;
    out.point_a = g.point_a + ra * g.normal;
    out.point_b = g.point_b - rb * g.normal;
    out.size = g.size;
    for (int i = 0; i < 4; ++i) out.id_a[i] = g.id_a[i], out.lambda[i] = g.lambda[i];
    out.bounded = g.bounded;
    out.warm_size = g.size;
    for (int i = 0; i < g.size; ++i) out.warm[i] = g.dirs[i];
    if (g.status == Status::NotConverged) {
      out.trusted = false;
      out.distance = std::min(out.distance, 0.0);
    }
  } else {
    double depth = 0.0;
    Eigen::Vector3d n = g.normal;
    EpaOptions eo;
    eo.tolerance = opt.epa_tolerance;
    // EPA starts from GJK's enclosing tetrahedron. That one depends on the first direction, so a warm-started
    // query re-runs GJK from the centres: the penetration depth is then a function of the pair alone (identical
    // for every caller), not of its history.
    Options cold = opt;
    cold.stop_above = std::numeric_limits<double>::infinity();
    const Result g0 = warm_direction || (warm_simplex && n_warm > 0) ? distance(A, B, Eigen::Vector3d(cb - ca), cold) : g;
    Eigen::Vector3d start[4];
    for (int i = 0; i < g0.simplex_size; ++i) start[i] = g0.tetra[i];
    if (g0.status == Status::Overlapping && completeSimplex(A, B, start, g0.simplex_size) &&
        epa(A, B, start, eo, depth, n))
      out.penetration = PenetrationMethod::EPA;
    else
      out.penetration = penetration(A, B, opt.max_iterations * 4, std::max(opt.tolerance, 1e-12), depth, n);
    if (out.penetration == PenetrationMethod::LibccdEPA || out.penetration == PenetrationMethod::MPR) {
      // libccd's depth is its inner polytope's face distance (a lower bound); the support value of A - B along
      // the direction is an upper bound of the depth: report that (conservative, as epa()).
      Eigen::Vector3d sa, sb;
      A.support(n, sa);
      B.support(-n, sb);
      const double h = n.dot(sa - sb);
      if (std::isfinite(h)) depth = std::max(depth, h);
    }
    if (out.penetration == PenetrationMethod::None) {
      out.trusted = false;
      depth = 0.0;
      n = cb - ca;
      n = n.squaredNorm() > 0.0 && n.allFinite() ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::UnitZ();
    }
    out.normal = n;
    out.distance = -depth - radii;
    Eigen::Vector3d sb;
    B.support(-n, sb);
    out.point_b = sb - rb * n;                       // B's deepest point into A
    out.point_a = out.point_b - out.distance * n;    // A's surface point facing it
    out.size = 1;
    Eigen::Vector3d sa;
    out.id_a[0] = A.support(n, sa);
    out.lambda[0] = 1.0;
  }
  // Nothing non-finite leaves: a non-finite answer is reported as an untrusted contact.
  if (!std::isfinite(out.distance) || !out.normal.allFinite() || !out.point_a.allFinite() ||
      !out.point_b.allFinite()) {
    out.trusted = false;
    out.distance = 0.0;
    out.normal = Eigen::Vector3d::UnitZ();
    out.point_a = ca.allFinite() ? ca : Eigen::Vector3d::Zero();
    out.point_b = cb.allFinite() ? cb : Eigen::Vector3d::Zero();
    out.size = 0;
    out.warm_size = 0;
    out.bounded = false;
  }
  return out;
}

// ------------------------------------------------------------------------------------------------------------------
// Basic shapes (world frame). Sphere and capsule are given by their cores (a point, a segment).
// ------------------------------------------------------------------------------------------------------------------
/// \brief A point (the core of a sphere).
struct PointShape {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  int support(const Eigen::Vector3d&, Eigen::Vector3d& out) const {
    out = p;
    return 0;
  }
  Eigen::Vector3d center() const { return p; }
};

/// \brief A segment p0-p1 (the core of a capsule).
struct SegmentShape {
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero(), p1 = Eigen::Vector3d::Zero();
  int support(const Eigen::Vector3d& d, Eigen::Vector3d& out) const {
    const bool second = d.dot(p1 - p0) > 0.0;
    out = second ? p1 : p0;
    return second ? 1 : 0;
  }
  Eigen::Vector3d center() const { return 0.5 * (p0 + p1); }
};

/// \brief A box of half extents `half` in the frame (R, p).
struct BoxShape {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  int support(const Eigen::Vector3d& d, Eigen::Vector3d& out) const {
    const Eigen::Vector3d l = R.transpose() * d;
    const Eigen::Vector3d c(l.x() >= 0 ? half.x() : -half.x(), l.y() >= 0 ? half.y() : -half.y(),
                            l.z() >= 0 ? half.z() : -half.z());
    out.noalias() = R * c;
    out += p;
    return (l.x() >= 0) | ((l.y() >= 0) << 1) | ((l.z() >= 0) << 2);
  }
  Eigen::Vector3d center() const { return p; }
};

/// \brief A cylinder of radius `radius` along the local z axis, |z| <= half_height, in the frame (R, p).
struct CylinderShape {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double radius = 0.0, half_height = 0.0;
  int support(const Eigen::Vector3d& d, Eigen::Vector3d& out) const {
    const Eigen::Vector3d l = R.transpose() * d;
    const double n = std::sqrt(l.x() * l.x() + l.y() * l.y());  // directions here are never below 1e-150
    Eigen::Vector3d c(0.0, 0.0, l.z() >= 0 ? half_height : -half_height);
    if (n > 1e-300) {
      const double s = radius / n;
      c.x() = s * l.x(), c.y() = s * l.y();
    }
    out.noalias() = R * c;
    out += p;
    return 0;
  }
  Eigen::Vector3d center() const { return p; }
  /// \brief The cylinder's point closest to x (closed form); false if x is inside (q untouched).
  bool closestPoint(const Eigen::Vector3d& x, Eigen::Vector3d& q) const {
    const Eigen::Vector3d axis = R.col(2);
    const Eigen::Vector3d rel = x - p;
    const double z = rel.dot(axis);
    const Eigen::Vector3d rv = rel - z * axis;
    const double rho = rv.norm();
    const bool out_r = rho > radius, out_z = std::abs(z) > half_height;
    if (!(out_r || out_z)) return false;
    q = p + std::clamp(z, -half_height, half_height) * axis + (out_r ? Eigen::Vector3d(rv * (radius / rho)) : rv);
    return q.allFinite();
  }
};

/// \brief A convex polytope: the hull of `n` vertices `v` (local frame), placed by (R, p). Does not own `v`.
struct PolytopeShape {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  const Eigen::Vector3d* v = nullptr;
  int n = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< local, for MPR (set by setCentroid())
  void setCentroid() {
    centroid.setZero();
    for (int i = 0; i < n; ++i) centroid += v[i];
    if (n > 0) centroid /= n;
  }
  int support(const Eigen::Vector3d& d, Eigen::Vector3d& out) const {
    const Eigen::Vector3d l = R.transpose() * d;
    int best = 0;
    double bv = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      const double x = v[i].dot(l);
      if (x > bv) bv = x, best = i;
    }
    out.noalias() = R * v[best];
    out += p;
    return best;
  }
  Eigen::Vector3d center() const { return R * centroid + p; }
};

}  // namespace gjk
}  // namespace continuum_avoidance
