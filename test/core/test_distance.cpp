// Body cover and full-body distance: containment of the exact tube (dense points, theta = 0 and theta_max), the
// over-approximation bound, closed forms (sphere vs straight tube, sphere vs tip disk, per-piece penetration), the
// conservative property against the exact tube, gradients against central finite differences (both charts, and
// d/dt), the broad phase's lower bound, degenerate inputs, option checks, and no allocation in the hot path.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "continuum_avoidance/core/body_cover.h"
#include "continuum_avoidance/core/distance.h"
#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/core/gjk.h"
#include "test_util.h"

// Counts heap allocations (for the allocation-free hot path check).
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace continuum_avoidance;

namespace {
std::mt19937 rng(31);
double uni(double a, double b) { return test::uniform(rng, a, b); }
Eigen::Matrix3d randomRotation() { return test::randomRotation(rng); }
Eigen::Vector3d randomVec(double s) { return test::randomVector(rng, s); }

/// Configurations to test: straight, fully bent (theta_max, random planes), and random.
std::vector<Eigen::VectorXd> configurations(const RobotModel& m, int n_random) {
  std::vector<Eigen::VectorXd> qs;
  qs.push_back(Eigen::VectorXd::Zero(m.numJoints()));
  for (int i = 0; i < 3; ++i) {
    Eigen::VectorXd q = test::randomConfiguration(m, rng);
    for (int k = 0; k < m.numSegments(); ++k) q[2 * k] = m.segment(k).theta_max;
    qs.push_back(q);
  }
  Eigen::VectorXd mixed = test::randomConfiguration(m, rng);
  mixed[0] = 0.0, mixed[4] = m.segment(2).theta_max;
  qs.push_back(mixed);
  for (int i = 0; i < n_random; ++i) qs.push_back(test::randomConfiguration(m, rng, 0.2));
  return qs;
}

/// Minimum signed distance over every pair (no culling).
double minDistance(const RobotModel& m, KinematicsData& d, const DistanceEvaluator& ev, const std::vector<Obstacle>& obs,
                   double t = 0.0) {
  double best = std::numeric_limits<double>::infinity();
  PairDistance pd;
  for (int p = 0; p < ev.numPieces(); ++p)
    for (int o = 0; o < static_cast<int>(obs.size()); ++o)
      for (int k = 0; k < static_cast<int>(obs[o].parts.size()); ++k) {
        ev.pairDistance(m, d, p, obs, o, k, t, false, Chart::UV, pd);
        best = std::min(best, pd.distance);
      }
  return best;
}

Obstacle sphereAt(const Eigen::Vector3d& c, double r) {
  return makeObstacle("s", {spherePart(r)}, Frame{Eigen::Matrix3d::Identity(), c});
}
}  // namespace

TEST(BodyCover, GrownRadiusClosedFormAndDerivative) {
  const double r = 0.032, L = 0.15;
  EXPECT_EQ(grownRadius(r, L, 8, 0.0), r);
  for (int k : {2, 4, 8, 12}) {
    for (double th : {1e-9, 5e-5, 9.99e-5, 1.001e-4, 0.01, 0.5, 1.0, 2.0, M_PI}) {
      const double rho = L / th, c = std::cos(th / (2.0 * k));
      const double closed = (rho + r) / c - rho;
      double dr;
      const double g = grownRadius(r, L, k, th, &dr);
      EXPECT_NEAR(g, closed, 1e-12 * (1.0 + rho)) << k << " " << th;
      const double h = 1e-6;
      const double fd = (grownRadius(r, L, k, th + h) - grownRadius(r, L, k, std::max(th - h, 0.0))) /
                        (th + h - std::max(th - h, 0.0));
      EXPECT_NEAR(dr, fd, 1e-7) << k << " " << th;
      EXPECT_GE(g, r);
    }
  }
}

TEST(BodyCover, PiecesContainTheExactTube) {
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  // GJK to 1e-14 m: a tube point on a piece's face (the polygons are tangent to the disks at theta = 0) must not
  // read as outside by GJK's default 1e-9 m tolerance (seen under --gtest_repeat: 9e-10 m).
  gjk::Options tight;
  tight.tolerance = 1e-14;
  for (int k : {2, 4, 8}) {
    for (int sides : {6, 16}) {
      DistanceOptions o;
      o.pieces_per_segment = k;
      o.polygon_sides = sides;
      DistanceEvaluator ev(m, o);
      long checked = 0, outside = 0;
      double worst = 0.0;
      for (const auto& q : configurations(m, 6)) {
        forwardKinematics(m, d, q, true);
        ev.setConfiguration(m, d);
        const int ns = 240;  // arc samples over the whole robot, both ends included
        for (int i = 0; i <= ns; ++i) {
          const double s = m.totalLength() * i / ns;
          const Frame F = frameAt(m, d, s);
          const int seg = m.segmentAt(s);
          const double f = (s - m.segmentStart(seg)) / m.segment(seg).length;
          const int local = std::min(static_cast<int>(f * k), k - 1);
          for (int a = 0; a < 24; ++a) {
            for (double rad : {1.0, 0.6, 0.0}) {
              const double psi = 2.0 * M_PI * a / 24 + 0.1;
              const Eigen::Vector3d x =
                  F * Eigen::Vector3d(rad * m.segment(seg).disk_radius * std::cos(psi),
                                      rad * m.segment(seg).disk_radius * std::sin(psi), 0.0);
              double best = std::numeric_limits<double>::infinity();
              // The piece that holds arc s, and its neighbours (points on a cut plane belong to both).
              for (int dp = -1; dp <= 1; ++dp) {
                const int piece = seg * k + local + dp;
                if (piece < 0 || piece >= ev.numPieces()) continue;
                const auto r = gjk::distance(ev.cover().shape(piece), gjk::PointShape{x}, Eigen::Vector3d::UnitX(),
                                             tight);
                best = std::min(best, r.status == gjk::Status::Overlapping ? 0.0 : r.upper);
              }
              ++checked;
              worst = std::max(worst, best);
              if (best > 1e-12) ++outside;
            }
          }
        }
      }
      EXPECT_EQ(outside, 0) << "k " << k << " m " << sides << ": worst " << worst << " m outside, of " << checked;
    }
  }
}

TEST(BodyCover, BoundingSphereAndCylinderHoldEveryVertexAndAreTight) {
  // The broad phase's two bounding volumes of a piece, set per segment in update() from the sub-arc transform (the
  // last piece from its own frames): the sphere (pieceSphereRadius()) and the cylinder about the chord
  // (pieceCylinderDistance()). Every vertex of every piece must be inside both (then their hull is: both are
  // convex), the per-segment values must equal the per-piece formulas, and both must be within cos(pi/m) of tight
  // (a polygon's vertices reach that fraction of its circumscribed circle's extent in any in-plane direction), so a
  // bound made too loose fails as well as one made too tight. Covers from coarse to k = 256 (the recurrence's
  // rounding), with the prototype's base and a rotated one far from the origin.
  const RobotModel proto = test::prototype();
  std::vector<SegmentParams> segs;
  for (int s = 0; s < proto.numSegments(); ++s) segs.push_back(proto.segment(s));
  const RobotModel moved(segs, Frame{randomRotation(), Eigen::Vector3d(3.7, -2.2, 1.1)});
  const DistanceOptions def;
  for (const RobotModel* m : {&proto, &moved}) {
    KinematicsData d(*m);
    for (const auto& km : std::vector<std::pair<int, int>>{{2, 24}, {def.pieces_per_segment, def.polygon_sides},
                                                           {12, 24}, {33, 5}, {256, 4}}) {
      const int k = km.first, sides = km.second;
      BodyCover cover(*m, k, sides);
      std::vector<Eigen::VectorXd> qs = configurations(*m, 3);
      qs.push_back(Eigen::VectorXd::Zero(m->numJoints()));
      for (size_t qi = 0; qi < qs.size(); ++qi) {
        forwardKinematics(*m, d, qs[qi], true);
        cover.update(*m, d);
        const std::string where = "k " + std::to_string(k) + " m " + std::to_string(sides) + " configuration " +
                                  std::to_string(qi) + (m == &moved ? " (moved base)" : "");
        for (int i = 0; i < cover.numPieces(); ++i) {
          const BodyPiece& p = cover.piece(i);
          const PieceShape ps = cover.shape(i);
          EXPECT_NEAR(p.sphere_r, pieceSphereRadius(p), 1e-11) << where << " piece " << i;
          EXPECT_NEAR(p.half_length, pieceHalfLength(p), 1e-11) << where << " piece " << i;
          const double h = 0.5 * (p.cs[1].c - p.cs[0].c).norm();
          EXPECT_LT(p.sphere_r, h + p.R + 1e-11);  // never looser than the old h + R'
          double far = 0.0, axial = 0.0;
          for (int id = 0; id < 2 * ps.m; ++id) {
            const Eigen::Vector3d v = ps.vertex(id);
            far = std::max(far, (v - p.sphere_c).norm());
            axial = std::max(axial, std::abs((v - p.sphere_c).dot(p.axis)));
            ASSERT_EQ(pieceCylinderDistance(p, v), 0.0) << where << " piece " << i << " vertex " << id
                                                        << " outside the bounding cylinder";
          }
          ASSERT_LE(far, p.sphere_r) << where << " piece " << i << " vertex outside the bounding sphere";
          ASSERT_LE(axial, p.half_length) << where << " piece " << i;
          // Tightness: the best vertex along the in-plane direction of w (sphere) or of the axis (cylinder) reaches
          // at least cos(pi / m) of the circle's value.
          const double c = std::cos(M_PI / sides);
          double far_lo = 0.0, tilt = 0.0;
          for (const CrossSection& cs : p.cs) {
            const Eigen::Vector3d w = cs.c - p.sphere_c;
            const double pw = std::hypot(w.dot(cs.e1), w.dot(cs.e2));
            far_lo = std::max(far_lo, std::sqrt(w.squaredNorm() + p.R * p.R + 2.0 * c * p.R * pw));
            tilt = std::max(tilt, cs.e1.cross(cs.e2).cross(p.axis).norm());
          }
          EXPECT_GE(far, far_lo - 1e-11) << where << " piece " << i;
          EXPECT_GE(axial, h + c * p.R * tilt - 1e-11) << where << " piece " << i;
          EXPECT_LE(p.half_length, h + p.R * tilt + 1e-11) << where << " piece " << i;
          if (qi + 1 == qs.size()) {  // straight: sqrt(h^2 + R^2) and h exactly
            EXPECT_NEAR(far, p.sphere_r, 1e-11);
            EXPECT_NEAR(axial, p.half_length, 1e-11);
          }
          // Points outside the cylinder along its axis and across it are at their closed-form distance.
          const Eigen::Vector3d across = (p.cs[0].e1 - p.cs[0].e1.dot(p.axis) * p.axis).normalized();
          EXPECT_NEAR(pieceCylinderDistance(p, p.sphere_c + (p.half_length + 0.01) * p.axis), 0.01, 1e-9);
          EXPECT_NEAR(pieceCylinderDistance(p, p.sphere_c + (p.R + 0.02) * across), 0.02, 1e-9);
        }
      }
    }
  }
}

TEST(Distance, CrossSectionDerivativeCacheIsOrderIndependent) {
  // The cross-section derivatives are extended lazily per segment, as far as a query needs: gradients queried in a
  // random piece order on one evaluator must equal (to the bit) those of a fresh evaluator per query (both cold:
  // a warm start changes the witness within GJK's tolerance, hence the gradient's last bits).
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  DistanceOptions cold;
  cold.warm_start = false;
  DistanceEvaluator ev(m, cold);
  PairDistance a, b;
  int compared = 0;
  for (int trial = 0; trial < 20; ++trial) {
    forwardKinematics(m, d, test::randomConfiguration(m, rng), true);
    ev.setConfiguration(m, d);
    std::vector<int> order(ev.numPieces());
    for (int i = 0; i < ev.numPieces(); ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), rng);
    for (int piece : order) {
      Eigen::Vector3d c;
      double rad;
      ev.pieceBoundingSphere(piece, c, rad);
      const std::vector<Obstacle> obs = {sphereAt(c + (rad + 0.02) * randomVec(1.0).normalized(), 0.01)};
      ev.pairDistance(m, d, piece, obs, 0, 0, 0.0, true, Chart::UV, a);
      DistanceEvaluator fresh(m, ev.options());
      fresh.setConfiguration(m, d);
      fresh.pairDistance(m, d, piece, obs, 0, 0, 0.0, true, Chart::UV, b);
      ASSERT_EQ(a.gradient.size(), b.gradient.size());
      for (int j = 0; j < a.gradient.size(); ++j) ASSERT_EQ(a.gradient[j], b.gradient[j]) << "piece " << piece;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 20 * ev.numPieces());
}

TEST(BodyCover, OverApproximationIsBelowOneMillimetreAtTheDefaults) {
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  DistanceEvaluator ev(m);
  const int sides = ev.options().polygon_sides;
  double worst = 0.0;
  for (const auto& q : configurations(m, 2)) {
    forwardKinematics(m, d, q, true);
    ev.setConfiguration(m, d);
    for (int p = 0; p < ev.numPieces(); p += 2) {
      const PieceShape ps = ev.cover().shape(p);
      // Vertices, and points on segments between the two end polygons (the inner chord is the worst place).
      for (int j = 0; j < sides; j += 2)
        for (int j2 = 0; j2 < sides; j2 += 2)
          for (double lam : {0.0, 0.5}) {
            const Eigen::Vector3d x = (1 - lam) * ps.vertex(j) + lam * ps.vertex(sides + j2);
            worst = std::max(worst, exactTubeDistance(m, d, x, 150));
          }
    }
  }
  std::printf("max distance of a piece point from the exact tube: %.3f mm\n", worst * 1e3);
  EXPECT_LE(worst, 1e-3);
  EXPECT_GT(worst, 1e-5);  // the check can fail: the pieces do stick out a little
}

TEST(Distance, SphereVersusStraightTubeClosedForm) {
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  forwardKinematics(m, d, Eigen::VectorXd::Zero(6), true);
  DistanceEvaluator ev(m);
  ev.setConfiguration(m, d);
  const double r = 0.032, Lt = m.totalLength();
  const double polygon_excess = r * (1.0 / std::cos(M_PI / ev.options().polygon_sides) - 1.0);
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d c(uni(-0.15, 0.15), uni(-0.15, 0.15), uni(-0.1, Lt + 0.1));
    const double rs = uni(0.005, 0.05);
    const double dr = std::max(std::hypot(c.x(), c.y()) - r, 0.0);
    const double dz = std::max({c.z() - Lt, -c.z(), 0.0});
    const double exact = std::hypot(dr, dz) - rs;
    if (exact < -rs + 1e-4) continue;  // centre inside the tube: per-piece penetration, tested below
    const double got = minDistance(m, d, ev, {sphereAt(c, rs)});
    EXPECT_LE(got, exact + 1e-9);
    EXPECT_GE(got, exact - polygon_excess - 1e-9);
  }
}

TEST(Distance, SphereVersusTipDiskClosedForm) {
  // A sphere in front of the tip disk, its centre over the disk: the distance is the axial gap (the tip face is
  // exact), for any configuration where nothing else of the body is nearer.
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  DistanceEvaluator ev(m);
  int n = 0;
  for (int i = 0; i < 400; ++i) {
    forwardKinematics(m, d, test::randomConfiguration(m, rng, 0.2), true);
    ev.setConfiguration(m, d);
    const Frame& tip = d.tip();
    const double h = uni(0.01, 0.1), rs = uni(0.001, 0.009);
    const Eigen::Vector3d c = tip * Eigen::Vector3d(uni(-0.02, 0.02), uni(-0.02, 0.02), h + rs);
    if (std::abs(exactTubeDistance(m, d, c) - (h + rs)) > 1e-9) continue;  // another part of the body is nearer
    EXPECT_NEAR(minDistance(m, d, ev, {sphereAt(c, rs)}), h, 1e-9);
    ++n;
  }
  EXPECT_GT(n, 200);
}

TEST(Distance, PerPiecePenetrationClosedForm) {
  // Straight pose: a sphere centred on the backbone in the middle of a piece penetrates that prism by
  // min(r, l/2) + r_s (the nearest face of the piece: its side, or one of its end planes).
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  forwardKinematics(m, d, Eigen::VectorXd::Zero(6), true);
  DistanceEvaluator ev(m);
  ev.setConfiguration(m, d);
  const int k = ev.options().pieces_per_segment;
  const double l = 0.15 / k;
  for (int p = 0; p < ev.numPieces(); ++p) {
    const double s = (p + 0.5) * l;
    const std::vector<Obstacle> obs = {sphereAt(Eigen::Vector3d(0, 0, s), 0.01)};
    PairDistance pd;
    ev.pairDistance(m, d, p, obs, 0, 0, 0.0, true, Chart::UV, pd);
    EXPECT_TRUE(pd.trusted);
    EXPECT_NEAR(pd.distance, -std::min(0.032, l / 2) - 0.01, 1e-6) << p;
    EXPECT_TRUE(pd.gradient.allFinite());
  }
}

TEST(Distance, ConservativeAgainstTheExactTube) {
  // Never larger than the exact tube's distance (+1e-6 m), and not smaller than it by more than the cover's
  // over-approximation.
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  DistanceEvaluator ev(m);
  int n = 0, boxes = 0;
  for (const auto& q : configurations(m, 40)) {
    forwardKinematics(m, d, q, true);
    ev.setConfiguration(m, d);
    for (int i = 0; i < 10; ++i) {
      const Eigen::Vector3d c = frameAt(m, d, uni(0.0, m.totalLength())).p + randomVec(0.1);
      const double rs = uni(0.005, 0.04);
      const double exact = exactTubeDistance(m, d, c) - rs;
      if (exact < 0.0) continue;
      const double got = minDistance(m, d, ev, {sphereAt(c, rs)});
      EXPECT_LE(got, exact + 1e-6);
      EXPECT_GE(got, exact - 1e-3);
      ++n;
    }
    // Boxes: the true distance is at most the distance from any tube point, so check against dense tube points.
    const Frame W{randomRotation(), frameAt(m, d, uni(0.0, m.totalLength())).p + randomVec(0.08)};
    const Eigen::Vector3d half(uni(0.005, 0.03), uni(0.005, 0.03), uni(0.005, 0.03));
    const Obstacle box = makeObstacle("b", {boxPart(2.0 * half)}, W);
    double sampled = std::numeric_limits<double>::infinity();
    for (int j = 0; j <= 300; ++j) {
      const Frame F = frameAt(m, d, m.totalLength() * j / 300.0);
      for (int a = 0; a < 32; ++a)
        for (double rad : {1.0, 0.5}) {
          const Eigen::Vector3d x = F * Eigen::Vector3d(rad * 0.032 * std::cos(2 * M_PI * a / 32),
                                                        rad * 0.032 * std::sin(2 * M_PI * a / 32), 0.0);
          const Eigen::Vector3d ql = W.R.transpose() * (x - W.p);
          sampled = std::min(sampled, (ql.cwiseAbs() - half).cwiseMax(0.0).norm());
        }
    }
    if (sampled > 1e-3) {
      EXPECT_LE(minDistance(m, d, ev, {box}), sampled + 1e-6);
      ++boxes;
    }
  }
  EXPECT_GT(n, 200);
  EXPECT_GT(boxes, 10);
}

namespace {
/// Central differences of pair (piece, obstacle 0, part 0) in the chart, at uv / q.
void checkGradients(Chart chart, const std::vector<ConvexPart>& shapes, double tol, int& tested, int& kinks) {
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  DistanceEvaluator ev(m);
  PairDistance pd, tmp;
  for (int trial = 0; trial < 60; ++trial) {
    Eigen::VectorXd q = test::randomConfiguration(m, rng);
    for (int k = 0; k < 3; ++k) q[2 * k] = std::max(q[2 * k], 0.05);  // away from the cone point at theta = 0
    Eigen::VectorXd x(6);
    if (chart == Chart::UV) thetaPhiToUV(q, x); else x = q;
    auto fk = [&](const Eigen::VectorXd& y) {
      if (chart == Chart::UV) forwardKinematicsUV(m, d, y, true); else forwardKinematics(m, d, y, true);
      ev.setConfiguration(m, d);
    };
    for (const auto& shape : shapes) {
      fk(x);
      const int piece = static_cast<int>(uni(0, ev.numPieces() - 1e-9));
      Eigen::Vector3d c;
      double rad;
      ev.pieceBoundingSphere(piece, c, rad);
      const std::vector<Obstacle> obs = {makeObstacle("o", {shape}, Frame{randomRotation(), c + randomVec(0.1)})};
      ev.pairDistance(m, d, piece, obs, 0, 0, 0.0, true, chart, pd);
      if (!pd.trusted || pd.distance < 1e-3) continue;
      const Eigen::VectorXd g = pd.gradient;
      bool kink = false;
      Eigen::VectorXd fd(6);
      const double h = 1e-5;
      const double d0 = pd.distance;
      for (int j = 0; j < 6; ++j) {
        Eigen::VectorXd y = x;
        y[j] += h;
        fk(y);
        ev.pairDistance(m, d, piece, obs, 0, 0, 0.0, false, chart, tmp);
        const double dp = tmp.distance;
        y[j] -= 2 * h;
        fk(y);
        ev.pairDistance(m, d, piece, obs, 0, 0, 0.0, false, chart, tmp);
        const double dm = tmp.distance;
        fd[j] = (dp - dm) / (2 * h);
        // One-sided slopes that disagree: the closest feature changes here (a kink), FD is meaningless.
        if (std::abs((dp - d0) / h - (d0 - dm) / h) > 1e-3) kink = true;
      }
      if (kink) {
        ++kinks;
        continue;
      }
      EXPECT_TRUE(test::expectNear(g, fd, tol)) << shapeTypeName(shape.type) << " piece " << piece;
      ++tested;
    }
  }
}
}  // namespace

TEST(Distance, GradientMatchesFiniteDifferencesUV) {
  int tested = 0, kinks = 0;
  checkGradients(Chart::UV,
                 {spherePart(0.02), boxPart(Eigen::Vector3d(0.04, 0.06, 0.03)), capsulePart(0.01, 0.08),
                  convexPart({{0, 0, 0}, {0.05, 0, 0}, {0, 0.05, 0}, {0, 0, 0.05}, {0.04, 0.04, 0.04}})},
                 2e-6, tested, kinks);
  std::printf("UV gradients checked: %d (skipped at kinks: %d)\n", tested, kinks);
  EXPECT_GT(tested, 150);
}

TEST(Distance, GradientMatchesFiniteDifferencesThetaPhiAndCylinder) {
  int tested = 0, kinks = 0;
  checkGradients(Chart::ThetaPhi, {spherePart(0.02), boxPart(Eigen::Vector3d(0.04, 0.06, 0.03))}, 2e-6, tested,
                 kinks);
  EXPECT_GT(tested, 70);
  int ct = 0, ck = 0;
  checkGradients(Chart::UV, {cylinderPart(0.02, 0.1)}, 1e-4, ct, ck);  // curved support: distance to 1e-9
  EXPECT_GT(ct, 30);
}

TEST(Distance, TimeDerivativeOfMovingObstacles) {
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  DistanceEvaluator ev(m);
  int n = 0;
  for (int trial = 0; trial < 100; ++trial) {
    forwardKinematics(m, d, test::randomConfiguration(m, rng), true);
    ev.setConfiguration(m, d);
    const int piece = static_cast<int>(uni(0, ev.numPieces() - 1e-9));
    Eigen::Vector3d c;
    double rad;
    ev.pieceBoundingSphere(piece, c, rad);
    MotionModel mm;
    mm.type = trial % 2 ? MotionModel::Type::Linear : MotionModel::Type::Oscillate;
    mm.velocity = randomVec(0.1);
    mm.amplitude = randomVec(0.05);
    mm.frequency = 0.5;
    const std::vector<Obstacle> obs = {
        makeObstacle("o", {boxPart(Eigen::Vector3d(0.03, 0.02, 0.05))}, Frame{randomRotation(), c + randomVec(0.1)}, mm)};
    const double t = uni(0.0, 2.0), h = 1e-6;
    PairDistance pd, a, b;
    ev.pairDistance(m, d, piece, obs, 0, 0, t, true, Chart::UV, pd);
    if (pd.distance < 1e-3) continue;
    ev.pairDistance(m, d, piece, obs, 0, 0, t + h, false, Chart::UV, a);
    ev.pairDistance(m, d, piece, obs, 0, 0, t - h, false, Chart::UV, b);
    const double fd = (a.distance - b.distance) / (2 * h);
    if (std::abs((a.distance - pd.distance) - (pd.distance - b.distance)) > 1e-9) continue;  // kink
    EXPECT_NEAR(pd.ddt, fd, 1e-6);
    ++n;
  }
  EXPECT_GT(n, 50);
}

TEST(Distance, BroadPhaseReportsLowerBoundsAndKeepsTheMinimum) {
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  const Scene scene = loadSceneFile(std::string(CA_PACKAGE_DIR) + "/config/scenes/example_scene.yaml");
  DistanceOptions culling;
  culling.broad_phase_cutoff = 0.02;
  DistanceOptions none;
  none.broad_phase_cutoff = 1e9;
  DistanceEvaluator ev(m, culling), all(m, none);
  DistanceResult r1, r2;
  int culled = 0;
  for (const auto& q : configurations(m, 30)) {
    forwardKinematics(m, d, q, true);
    ev.setConfiguration(m, d);
    all.setConfiguration(m, d);
    ev.allPairs(m, d, scene.obstacles, 1.0, true, Chart::UV, r1);
    all.allPairs(m, d, scene.obstacles, 1.0, true, Chart::UV, r2);
    ASSERT_EQ(r1.pairs.size(), r2.pairs.size());
    ASSERT_EQ(r1.pairs.size(), static_cast<size_t>(ev.numPieces()) * 9u);
    for (size_t i = 0; i < r1.pairs.size(); ++i) {
      const PairDistance& a = r1.pairs[i];
      const PairDistance& b = r2.pairs[i];
      ASSERT_EQ(a.piece, b.piece);
      ASSERT_EQ(a.part, b.part);
      EXPECT_FALSE(b.culled);
      if (a.culled) {
        ++culled;
        EXPECT_GT(a.distance, culling.broad_phase_cutoff);
        EXPECT_LE(a.distance, b.distance + 1e-12);
      } else {
        EXPECT_NEAR(a.distance, b.distance, 1e-9);  // equal up to GJK's tolerance (warm starts differ)
      }
    }
    if (r2.min_distance <= culling.broad_phase_cutoff) {
      EXPECT_NEAR(r1.min_distance, r2.min_distance, 1e-9);
      EXPECT_FALSE(r1.pairs[r1.min_pair].culled);
    }
    EXPECT_EQ(r2.pairs[r2.min_pair].distance, r2.min_distance);
  }
  EXPECT_GT(culled, 1000);
}

// The broad phase's closed-form bound of a box, cylinder or capsule part (the piece's bounding sphere against the
// part itself) is a lower bound: on obstacles placed 0-40 mm from the body, single parts and offset parts of a
// composite, no pair whose exact distance is within the cut-off is culled, and every culled distance is below the
// exact one.
TEST(Distance, ClosedFormPartBoundsNeverCullAPairWithinTheCutoff) {
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  DistanceOptions culling;
  culling.broad_phase_cutoff = 0.03;
  DistanceOptions none;
  none.broad_phase_cutoff = 1e9;
  DistanceEvaluator ev(m, culling), all(m, none);
  DistanceResult r1, r2;
  int culled = 0, near_cutoff = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::VectorXd q(6);
    for (int k = 0; k < 3; ++k) q[2 * k] = uni(0.0, m.segment(k).theta_max), q[2 * k + 1] = uni(-M_PI, M_PI);
    forwardKinematics(m, d, q, true);
    ev.setConfiguration(m, d);
    all.setConfiguration(m, d);
    const Eigen::Vector3d body_point = d.seg[trial % 3].end.p;  // a segment end disk's centre
    std::vector<ConvexPart> parts = {boxPart(Eigen::Vector3d(uni(0.0, 0.1), uni(0.01, 0.1), uni(0.01, 0.1))),
                                     cylinderPart(uni(0.005, 0.05), uni(0.0, 0.12)),
                                     capsulePart(uni(0.005, 0.04), uni(0.0, 0.1))};
    std::vector<Obstacle> obs;
    for (size_t i = 0; i < parts.size(); ++i) {
      const Eigen::Vector3d at = body_point + uni(0.01, 0.09) * randomVec(1.0).normalized();
      obs.push_back(makeObstacle("single" + std::to_string(i), {parts[i]}, Frame{randomRotation(), at}));
    }
    std::vector<ConvexPart> offset = parts;  // the same parts, off the composite's origin and turned
    for (auto& p : offset) p.pose = Frame{randomRotation(), randomVec(0.05)};
    obs.push_back(makeObstacle("composite", offset, Frame{randomRotation(), body_point + randomVec(0.04)}));
    ev.allPairs(m, d, obs, 0.0, false, Chart::UV, r1);
    all.allPairs(m, d, obs, 0.0, false, Chart::UV, r2);
    ASSERT_EQ(r1.pairs.size(), r2.pairs.size());
    for (size_t i = 0; i < r1.pairs.size(); ++i) {
      const PairDistance& a = r1.pairs[i];
      const PairDistance& b = r2.pairs[i];
      if (!a.culled) continue;
      ++culled;
      if (b.distance < culling.broad_phase_cutoff + 0.01) ++near_cutoff;
      ASSERT_GT(b.distance, culling.broad_phase_cutoff - 1e-9)
          << "pair " << i << " (obstacle " << a.obstacle << ", part " << a.part << ") culled at exact distance "
          << b.distance;
      ASSERT_LE(a.distance, b.distance + 1e-9) << "pair " << i << ": culled bound above the exact distance";
    }
  }
  EXPECT_GT(culled, 10000);
  EXPECT_GT(near_cutoff, 500);  // the bound is exercised where it matters, just beyond the cut-off
}

TEST(Distance, DegenerateInputsAreFiniteAndNeverClear) {
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  forwardKinematics(m, d, Eigen::VectorXd::Zero(6), true);
  DistanceEvaluator ev(m);
  ev.setConfiguration(m, d);
  PairDistance pd;
  const int last = ev.numPieces() - 1;
  // Sphere centre exactly at the tip centre; a sphere touching the tip face; coincident with the base centre.
  for (const auto& o : {sphereAt(d.tip().p, 0.01), sphereAt(d.tip().p + Eigen::Vector3d(0, 0, 0.01), 0.01)}) {
    ev.pairDistance(m, d, last, {o}, 0, 0, 0.0, true, Chart::UV, pd);
    EXPECT_TRUE(std::isfinite(pd.distance) && pd.gradient.allFinite() && pd.normal.allFinite());
    EXPECT_LE(pd.distance, 1e-9);
  }
  ev.pairDistance(m, d, 0, {sphereAt(Eigen::Vector3d::Zero(), 0.0)}, 0, 0, 0.0, true, Chart::UV, pd);
  EXPECT_LE(pd.distance, 1e-9);
  // Zero-volume box (bypassing validation) lying across the body, and a far one.
  Obstacle flat = makeObstacle("f", {boxPart(Eigen::Vector3d(0.2, 0.2, 0.0))}, Frame{Eigen::Matrix3d::Identity(),
                                                                                   Eigen::Vector3d(0, 0, 0.2)});
  ev.pairDistance(m, d, 10, {flat}, 0, 0, 0.0, true, Chart::UV, pd);
  EXPECT_TRUE(std::isfinite(pd.distance));
  // NaN and infinite obstacle data: never NaN out, never clear.
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    ev.pairDistance(m, d, 3, {sphereAt(Eigen::Vector3d(bad, 0, 0.1), 0.01)}, 0, 0, 0.0, true, Chart::UV, pd);
    EXPECT_FALSE(pd.trusted);
    EXPECT_LE(pd.distance, 0.0);
    EXPECT_TRUE(pd.gradient.allFinite() && pd.normal.allFinite() && pd.point_on_body.allFinite());
    ev.pairDistance(m, d, 3, {sphereAt(Eigen::Vector3d(0.1, 0, 0.1), 0.01)}, 0, 0, bad, true, Chart::UV, pd);
    EXPECT_FALSE(pd.trusted);
    EXPECT_LE(pd.distance, 0.0);
  }
  // Bad indices: no crash, reported as an untrusted contact.
  ev.pairDistance(m, d, 999, {flat}, 0, 0, 0.0, true, Chart::UV, pd);
  EXPECT_FALSE(pd.trusted);
  ev.pairDistance(m, d, 0, {flat}, 0, 3, 0.0, true, Chart::UV, pd);
  EXPECT_FALSE(pd.trusted);
}

TEST(Distance, InvalidOptionsAreRejectedByName) {
  const RobotModel m = test::prototype();
  DistanceOptions o;
  o.pieces_per_segment = 1;
  o.polygon_sides = 2;
  o.broad_phase_cutoff = -1;
  o.tolerance = 0.0;
  try {
    DistanceEvaluator ev(m, o);
    FAIL();
  } catch (const ConfigError& e) {
    const std::string w = e.what();
    for (const char* key : {"pieces_per_segment", "polygon_sides", "broad_phase_cutoff", "tolerance"})
      EXPECT_NE(w.find(key), std::string::npos) << key << "\n" << w;
  }
}

TEST(Distance, HotPathDoesNotAllocate) {
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  DistanceEvaluator ev(m);
  const Scene scene = loadSceneFile(std::string(CA_PACKAGE_DIR) + "/config/scenes/example_scene.yaml");
  DistanceResult res;
  PairDistance pd;
  Eigen::VectorXd uv(6);
  uv << 0.3, 0.2, -0.5, 0.4, 0.1, -0.9;
  forwardKinematicsUV(m, d, uv, true);
  ev.setConfiguration(m, d);
  ev.allPairs(m, d, scene.obstacles, 0.0, true, Chart::UV, res);  // sizes the buffers once
  ev.pairDistance(m, d, 0, scene.obstacles, 0, 0, 0.0, true, Chart::UV, pd);
  const long before = g_allocations.load();
  for (int i = 0; i < 50; ++i) {
    uv[0] = 0.01 * i;
    forwardKinematicsUV(m, d, uv, true);
    ev.setConfiguration(m, d);
    for (int p = 0; p < ev.numPieces(); ++p)
      ev.pairDistance(m, d, p, scene.obstacles, i % 6, 0, 0.1 * i, true, Chart::UV, pd);
    ev.allPairs(m, d, scene.obstacles, 0.1 * i, true, Chart::UV, res);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(BodyCover, HillClimbingSupportMatchesBruteForce) {
  // PieceShape::support() hill-climbs from its previous vertex: on sequences of random, slowly turning and
  // reversed directions it must return a vertex of maximal value (against a scan of all 2m vertices), with its id.
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  BodyCover cover(m, 12, 24);
  int checked = 0;
  for (int trial = 0; trial < 50; ++trial) {
    forwardKinematics(m, d, test::randomConfiguration(m, rng), true);
    cover.update(m, d);
    const PieceShape ps = cover.shape(static_cast<int>(uni(0, cover.numPieces() - 1e-9)));
    Eigen::Vector3d dir = randomVec(1.0);
    for (int step = 0; step < 60; ++step) {
      if (step % 20 == 19) dir = -dir;                        // reversal: the climb goes half way round
      else if (step % 5 == 4) dir = randomVec(1.0);           // a jump
      else dir += 0.05 * randomVec(1.0);                      // GJK-like small turns
      Eigen::Vector3d out;
      const int id = ps.support(dir, out);
      double best = -HUGE_VAL;
      for (int j = 0; j < 2 * ps.m; ++j) best = std::max(best, dir.dot(ps.vertex(j)));
      EXPECT_GE(dir.dot(out), best - 1e-15 * (1.0 + std::abs(best))) << trial << " " << step;
      EXPECT_TRUE(test::expectNear(out, ps.vertex(id), 1e-15));
      ++checked;
    }
  }
  EXPECT_EQ(checked, 3000);
  // Directions along or next to a polygon's normal (every vertex nearly ties), tiny and huge ones, zero and
  // non-finite ones: a maximal vertex (finite directions) and always an id in range.
  forwardKinematics(m, d, test::randomConfiguration(m, rng), true);
  cover.update(m, d);
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < cover.numPieces(); ++i) {
    const PieceShape ps = cover.shape(i);
    const Eigen::Vector3d n = ps.piece->cs[0].e1.cross(ps.piece->cs[0].e2);
    for (const Eigen::Vector3d dir : std::vector<Eigen::Vector3d>
         {Eigen::Vector3d(n), Eigen::Vector3d(-n), Eigen::Vector3d(n + 1e-9 * randomVec(1.0)),
          Eigen::Vector3d(n + 1e-15 * randomVec(1.0)), Eigen::Vector3d(1e-300 * randomVec(1.0)),
          Eigen::Vector3d(1e200 * randomVec(1.0)), Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(nan, 1.0, 0.0),
          Eigen::Vector3d(inf, -inf, 0.0), Eigen::Vector3d(0.0, 0.0, nan)}) {
      Eigen::Vector3d out;
      const int id = ps.support(dir, out);
      ASSERT_GE(id, 0);
      ASSERT_LT(id, 2 * ps.m);
      ASSERT_GE(ps.hint[0], 0);
      ASSERT_LT(ps.hint[0], ps.m);
      if (!dir.allFinite()) continue;
      double best = -HUGE_VAL, size = 0.0;
      for (int j = 0; j < 2 * ps.m; ++j) {
        best = std::max(best, dir.dot(ps.vertex(j)));
        size = std::max(size, ps.vertex(j).norm());
      }
      // Rounding: relative to |d| |x| (the dot products cancel), not to the value.
      EXPECT_GE(dir.dot(out), best - 1e-14 * dir.norm() * size - 1e-300)  // (and subnormal products)
          << "piece " << i << " direction " << dir.transpose() << ": short by " << best - dir.dot(out);
    }
  }
}
