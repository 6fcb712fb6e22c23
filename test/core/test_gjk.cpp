// GJK signed distance on libccd conventions: closed forms on thousands of random poses (sphere-sphere, box-sphere,
// capsule-capsule, cylinder-sphere), KKT optimality of the witnesses on polytope pairs, penetration depths, and the
// degenerate cases (touching, coincident, zero-volume, coplanar): finite, and untrusted results never reported clear.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "continuum_avoidance/core/gjk.h"
#include "continuum_avoidance/core/part_shape.h"
#include "test_util.h"

using namespace continuum_avoidance;

namespace {
std::mt19937 rng(11);
double uni(double a, double b) { return test::uniform(rng, a, b); }
Eigen::Matrix3d randomRotation() { return test::randomRotation(rng); }
Eigen::Vector3d randomVec(double s) { return test::randomVector(rng, s); }

/// Closest points of segments p1q1, p2q2 (Ericson 5.1.9), as an independent reference.
double segmentSegmentDistance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                              const Eigen::Vector3d& q2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.dot(d1), e = d2.dot(d2), f = d2.dot(r);
  double s, t;
  const double c = d1.dot(r), b = d1.dot(d2), denom = a * e - b * b;
  s = denom > 1e-300 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return ((p1 + d1 * s) - (p2 + d2 * t)).norm();
}

/// Signed distance from point x to a box (half extents h, frame R, p).
double pointBoxSigned(const Eigen::Vector3d& x, const Eigen::Matrix3d& R, const Eigen::Vector3d& p,
                      const Eigen::Vector3d& h) {
  const Eigen::Vector3d q = R.transpose() * (x - p);
  const Eigen::Vector3d d = q.cwiseAbs() - h;
  const double outside = d.cwiseMax(0.0).norm();
  const double inside = std::min(d.maxCoeff(), 0.0);
  return outside + inside;
}

void expectKkt(const gjk::SignedResult& r, double tol) {
  EXPECT_TRUE(test::expectNear(r.point_b - r.point_a, r.distance * r.normal, tol));
  EXPECT_NEAR(r.normal.norm(), 1.0, 1e-12);
}

gjk::Options opts() { return gjk::Options(); }
}  // namespace

TEST(Gjk, SphereSphereClosedForm) {
  for (int i = 0; i < 3000; ++i) {
    gjk::PointShape a{randomVec(0.3)}, b{randomVec(0.3)};
    const double ra = uni(0.001, 0.1), rb = uni(0.001, 0.1);
    const auto r = gjk::signedDistance(a, ra, b, rb, opts());
    EXPECT_TRUE(r.trusted);
    EXPECT_NEAR(r.distance, (a.p - b.p).norm() - ra - rb, 1e-12);
    expectKkt(r, 1e-12);
  }
}

TEST(Gjk, BoxSphereClosedFormSeparatedAndPenetrating) {
  int penetrating = 0, untrusted = 0;
  for (int i = 0; i < 4000; ++i) {
    ConvexPart box = boxPart(Eigen::Vector3d(uni(0.01, 0.3), uni(0.01, 0.3), uni(0.01, 0.3)));
    const Frame W{randomRotation(), randomVec(0.2)};
    PartShape B;
    B.set(box, W);
    gjk::PointShape s{randomVec(0.3)};
    const double rs = uni(0.0, 0.05);
    const auto r = gjk::signedDistance(s, rs, B, 0.0, opts());
    const double exact = pointBoxSigned(s.p, W.R, W.p, 0.5 * box.size) - rs;
    ASSERT_TRUE(std::isfinite(r.distance));
    if (!r.trusted) {
      EXPECT_LE(r.distance, 0.0);
      ++untrusted;
      continue;
    }
    penetrating += exact < 0;
    EXPECT_NEAR(r.distance, exact, 1e-6) << "sphere " << s.p.transpose() << " r " << rs;
    expectKkt(r, 1e-6);
  }
  EXPECT_GT(penetrating, 100);
  EXPECT_LE(untrusted, 4);
}

TEST(Gjk, CapsuleCapsuleClosedForm) {
  for (int i = 0; i < 4000; ++i) {
    PartShape A, B;
    A.set(capsulePart(uni(0.005, 0.05), uni(0.01, 0.3)), Frame{randomRotation(), randomVec(0.2)});
    B.set(capsulePart(uni(0.005, 0.05), uni(0.01, 0.3)), Frame{randomRotation(), randomVec(0.2)});
    const auto r = gjk::signedDistance(A, A.radius, B, B.radius, opts());
    const double seg = segmentSegmentDistance(A.segment.p0, A.segment.p1, B.segment.p0, B.segment.p1);
    ASSERT_TRUE(std::isfinite(r.distance));
    if (seg < 1e-6) continue;  // crossing cores: penetration depth has no simple closed form
    EXPECT_TRUE(r.trusted);
    EXPECT_NEAR(r.distance, seg - A.radius - B.radius, 1e-9);
    expectKkt(r, 1e-9);
  }
}

TEST(Gjk, CylinderSphereClosedForm) {
  int n = 0;
  for (int i = 0; i < 3000; ++i) {
    const double rc = uni(0.01, 0.1), h = uni(0.02, 0.3);
    PartShape C;
    const Frame W{randomRotation(), randomVec(0.1)};
    C.set(cylinderPart(rc, h), W);
    gjk::PointShape s{randomVec(0.3)};
    const Eigen::Vector3d q = W.R.transpose() * (s.p - W.p);
    const double dr = std::max(std::hypot(q.x(), q.y()) - rc, 0.0), dz = std::max(std::abs(q.z()) - 0.5 * h, 0.0);
    const double exact = std::hypot(dr, dz);
    if (exact < 1e-3) continue;  // inside or touching: no closed form for the curved penetration here
    const auto r = gjk::signedDistance(s, 0.02, C, 0.0, opts());
    EXPECT_TRUE(r.trusted) << r.iterations;
    EXPECT_NEAR(r.distance, exact - 0.02, 1e-6);
    EXPECT_LE(r.distance, exact - 0.02 + 1e-9);  // lower bound: never over-estimates
    ++n;
  }
  EXPECT_GT(n, 1000);
}

TEST(Gjk, PolytopeWitnessesAreOptimal) {
  // KKT: the witnesses realise the distance and the normal is a separating direction: A's support value along n is
  // reached at point_a and B's support along -n at point_b.
  for (int i = 0; i < 2000; ++i) {
    std::vector<Eigen::Vector3d> va(12), vb(12);
    for (auto& v : va) v = randomVec(0.05);
    for (auto& v : vb) v = randomVec(0.05);
    PartShape A, B;
    const ConvexPart pa = convexPart(va), pb = convexPart(vb);
    A.set(pa, Frame{randomRotation(), randomVec(0.2)});
    B.set(pb, Frame{randomRotation(), randomVec(0.2)});
    const auto r = gjk::signedDistance(A, 0.0, B, 0.0, opts());
    ASSERT_TRUE(std::isfinite(r.distance));
    if (r.distance <= 1e-6) continue;
    expectKkt(r, 1e-8);
    Eigen::Vector3d sa, sb;
    A.support(r.normal, sa);
    B.support(-r.normal, sb);
    EXPECT_NEAR(sa.dot(r.normal), r.point_a.dot(r.normal), 1e-8);
    EXPECT_NEAR(sb.dot(r.normal), r.point_b.dot(r.normal), 1e-8);
  }
}

TEST(Gjk, PenetrationDepthOfSphereInBox) {
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d half(uni(0.05, 0.2), uni(0.05, 0.2), uni(0.05, 0.2));
    PartShape B;
    const Frame W{randomRotation(), randomVec(0.1)};
    B.set(boxPart(2.0 * half), W);
    const Eigen::Vector3d local(uni(-0.9, 0.9) * half.x(), uni(-0.9, 0.9) * half.y(), uni(-0.9, 0.9) * half.z());
    gjk::PointShape s{W * local};
    const double rs = 0.01;
    const auto r = gjk::signedDistance(s, rs, B, 0.0, opts());
    const double exact = pointBoxSigned(s.p, W.R, W.p, half) - rs;
    ASSERT_TRUE(std::isfinite(r.distance));
    if (!r.trusted) {
      EXPECT_LE(r.distance, 0.0);
      continue;
    }
    EXPECT_EQ(r.gjk_status, gjk::Status::Overlapping);
    EXPECT_NEAR(r.distance, exact, 1e-6);
  }
}

TEST(Gjk, DegenerateInputsGiveFiniteAnswers) {
  gjk::Options o;
  // Touching boxes (face to face), and a sphere touching a face.
  PartShape A, B;
  A.set(boxPart(Eigen::Vector3d(0.2, 0.2, 0.2)), Frame{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0)});
  B.set(boxPart(Eigen::Vector3d(0.2, 0.2, 0.2)), Frame{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.2, 0.05, 0)});
  auto r = gjk::signedDistance(A, 0.0, B, 0.0, o);
  EXPECT_TRUE(std::isfinite(r.distance));
  EXPECT_NEAR(r.distance, 0.0, 1e-6);
  gjk::PointShape p{Eigen::Vector3d(0.15, 0.0, 0.0)};
  r = gjk::signedDistance(A, 0.0, p, 0.05, o);
  EXPECT_TRUE(std::isfinite(r.distance));
  EXPECT_NEAR(r.distance, 0.0, 1e-6);
  // Coincident centres: two spheres, sphere at a box centre.
  gjk::PointShape c1{Eigen::Vector3d(0.1, 0.1, 0.1)}, c2{Eigen::Vector3d(0.1, 0.1, 0.1)};
  r = gjk::signedDistance(c1, 0.05, c2, 0.02, o);
  EXPECT_TRUE(std::isfinite(r.distance));
  EXPECT_LE(r.distance, 0.0);
  EXPECT_TRUE(r.normal.allFinite());
  gjk::PointShape c0{Eigen::Vector3d::Zero()};
  r = gjk::signedDistance(A, 0.0, c0, 0.0, o);
  EXPECT_TRUE(std::isfinite(r.distance));
  EXPECT_LE(r.distance, 0.0);
  // Zero-volume box (a square) against a sphere above it, and against one in its plane.
  PartShape F;
  gjk::BoxShape flat;
  flat.half = Eigen::Vector3d(0.1, 0.1, 0.0);
  F.type = ShapeType::Box;
  F.box = flat;
  gjk::PointShape above{Eigen::Vector3d(0.02, 0.03, 0.3)};
  r = gjk::signedDistance(F, 0.0, above, 0.1, o);
  EXPECT_TRUE(r.trusted);
  EXPECT_NEAR(r.distance, 0.2, 1e-9);
  gjk::PointShape inplane{Eigen::Vector3d(0.02, 0.03, 0.0)};
  r = gjk::signedDistance(F, 0.0, inplane, 0.1, o);
  EXPECT_TRUE(std::isfinite(r.distance));
  EXPECT_LE(r.distance, 0.0);
  // Coplanar faces: two flat squares in the same plane, apart and overlapping.
  PartShape G = F;
  G.box.p = Eigen::Vector3d(0.3, 0.0, 0.0);
  r = gjk::signedDistance(F, 0.0, G, 0.0, o);
  EXPECT_NEAR(r.distance, 0.1, 1e-9);
  G.box.p = Eigen::Vector3d(0.05, 0.0, 0.0);
  r = gjk::signedDistance(F, 0.0, G, 0.0, o);
  EXPECT_TRUE(std::isfinite(r.distance));
  EXPECT_LE(r.distance, 0.0);
  // A polytope whose vertices are all the same point, and a segment of zero length.
  std::vector<Eigen::Vector3d> same(6, Eigen::Vector3d(0.5, 0, 0));
  gjk::PolytopeShape P;
  P.v = same.data();
  P.n = 6;
  P.setCentroid();
  gjk::SegmentShape zero{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0)};
  r = gjk::signedDistance(P, 0.0, zero, 0.1, o);
  EXPECT_NEAR(r.distance, 0.4, 1e-12);
}

TEST(Gjk, NonFiniteInputIsNeverReportedClear) {
  gjk::PointShape a{Eigen::Vector3d(std::nan(""), 0, 0)};
  PartShape B;
  B.set(boxPart(Eigen::Vector3d(0.1, 0.1, 0.1)), Frame());
  const auto r = gjk::signedDistance(a, 0.0, B, 0.0, gjk::Options());
  EXPECT_FALSE(r.trusted);
  EXPECT_LE(r.distance, 0.0);
  EXPECT_TRUE(std::isfinite(r.distance) && r.normal.allFinite() && r.point_a.allFinite() && r.point_b.allFinite());
  gjk::PointShape inf{Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0)};
  const auto r2 = gjk::signedDistance(inf, 0.0, B, 0.0, gjk::Options());
  EXPECT_FALSE(r2.trusted);
  EXPECT_LE(r2.distance, 0.0);
}

TEST(Gjk, IterationCapGivesUntrustedCollisionNotClear) {
  // A sphere near a cylinder's curved side needs several iterations; with a cap of 1 GJK cannot converge.
  PartShape C;
  C.set(cylinderPart(0.1, 0.3), Frame{randomRotation(), Eigen::Vector3d::Zero()});
  gjk::Options o;
  o.max_iterations = 1;
  int untrusted = 0;
  for (int i = 0; i < 200; ++i) {
    gjk::PointShape s{randomVec(0.5)};
    const auto r = gjk::signedDistance(s, 0.0, C, 0.0, o);
    ASSERT_TRUE(std::isfinite(r.distance));
    if (!r.trusted) {
      ++untrusted;
      EXPECT_LE(r.distance, 0.0);
    }
  }
  EXPECT_GT(untrusted, 10);
}

// ---------------------------------------------------------------------------------------------------------------
// The core's EPA (epa()) and the body piece's hill-climbing support function.
// ---------------------------------------------------------------------------------------------------------------

TEST(Gjk, EpaPointInCylinderClosedForm) {
  // A point inside a cylinder: the penetration depth is min(r - radial, h - |z|) (side or cap). The cylinder is a
  // curved support function, so EPA only converges to its tolerance: within 1e-6 m, and never shallower.
  int n = 0;
  for (int i = 0; i < 2000; ++i) {
    const double rad = uni(0.02, 0.1), hh = uni(0.02, 0.2);
    PartShape C;
    const Frame W{randomRotation(), randomVec(0.1)};
    C.set(cylinderPart(rad, 2.0 * hh), W);
    const double rr = rad * std::sqrt(uni(0.0, 0.95)), ang = uni(-M_PI, M_PI), z = uni(-0.95, 0.95) * hh;
    gjk::PointShape s{W * Eigen::Vector3d(rr * std::cos(ang), rr * std::sin(ang), z)};
    const double rs = 0.005;
    const auto r = gjk::signedDistance(C, 0.0, s, rs, opts());
    const double exact = -std::min(rad - rr, hh - std::abs(z)) - rs;
    ASSERT_TRUE(std::isfinite(r.distance));
    ASSERT_TRUE(r.trusted) << i;
    EXPECT_EQ(r.gjk_status, gjk::Status::Overlapping);
    EXPECT_EQ(r.penetration, gjk::PenetrationMethod::EPA) << i;
    EXPECT_NEAR(r.distance, exact, 1e-6) << i;
    EXPECT_LE(r.distance, exact + 1e-12) << i;  // conservative: the depth is an upper bound
    ++n;
  }
  EXPECT_EQ(n, 2000);
}

TEST(Gjk, EpaDepthBracketsTheTrueDepthAndIgnoresWarmStarts) {
  // On random overlapping polytopes: translating B by (depth + 1e-9) along the normal separates the pair (the
  // depth is an upper bound), translating it by (depth - 2e-6) does not (it is within 1e-6 of the true depth), and
  // a warm start (any first direction) gives the identical penetration result.
  int n = 0;
  for (int i = 0; i < 600; ++i) {
    std::vector<Eigen::Vector3d> va(12), vb(12);
    for (auto& x : va) x = randomVec(0.05);
    for (auto& x : vb) x = randomVec(0.05);
    const ConvexPart pa = convexPart(va), pb = convexPart(vb);
    PartShape A, B;
    A.set(pa, Frame{randomRotation(), randomVec(0.02)});
    B.set(pb, Frame{randomRotation(), randomVec(0.02)});
    const auto r = gjk::signedDistance(A, 0.0, B, 0.0, opts());
    if (r.gjk_status != gjk::Status::Overlapping || r.distance > -1e-4) continue;
    ASSERT_TRUE(r.trusted);
    EXPECT_EQ(r.penetration, gjk::PenetrationMethod::EPA) << i;
    PartShape far = B, near = B;
    far.polytope.p += (-r.distance + 1e-9) * r.normal;
    near.polytope.p += (-r.distance - 2e-6) * r.normal;
    EXPECT_GE(gjk::signedDistance(A, 0.0, far, 0.0, opts()).distance, -1e-9) << i;
    EXPECT_LT(gjk::signedDistance(A, 0.0, near, 0.0, opts()).distance, 0.0) << i;
    const Eigen::Vector3d warm = randomVec(1.0);
    const auto rw = gjk::signedDistance(A, 0.0, B, 0.0, opts(), &warm);
    EXPECT_EQ(rw.distance, r.distance) << i;
    EXPECT_TRUE(test::expectNear(rw.normal, r.normal, 0.0));
    ++n;
  }
  EXPECT_GT(n, 100);
}

TEST(Gjk, EpaRejectsADegenerateStartAndTheCallerFallsBack) {
  // A flat "tetrahedron" is refused (returns false, outputs untouched), so signedDistance() goes to libccd.
  const Eigen::Vector3d flat[4] = {{-1, -1, 0}, {1, -1, 0}, {0, 1, 0}, {0, 0, 0}};
  gjk::PointShape a, b;
  double depth = -7.0;
  Eigen::Vector3d n(3, 4, 5);
  EXPECT_FALSE(gjk::epa(a, b, flat, gjk::EpaOptions(), depth, n));
  EXPECT_EQ(depth, -7.0);
  EXPECT_EQ(n, Eigen::Vector3d(3, 4, 5));
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::nan(""));
  const Eigen::Vector3d bad[4] = {nan, nan, nan, nan};
  EXPECT_FALSE(gjk::epa(a, b, bad, gjk::EpaOptions(), depth, n));
}
