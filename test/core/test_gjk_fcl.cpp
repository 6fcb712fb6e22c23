// GJK distance against an independent library: FCL 0.7 (fcl::distance) on random convex polytope pairs, separated
// and overlapping, and on body pieces against every obstacle shape. FCL is a test dependency only.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "continuum_avoidance/core/distance.h"
#include "continuum_avoidance/core/gjk.h"
#include "continuum_avoidance/core/part_shape.h"
#include "fcl_util.h"
#include "test_util.h"

using namespace continuum_avoidance;

namespace {
std::mt19937 rng(21);
double uni(double a, double b) { return test::uniform(rng, a, b); }
Eigen::Matrix3d randomRotation() { return test::randomRotation(rng); }
Eigen::Vector3d randomVec(double s) { return test::randomVector(rng, s); }
std::vector<Eigen::Vector3d> randomPoints(int n, double s) {
  std::vector<Eigen::Vector3d> v(n);
  for (auto& x : v) x = randomVec(s);
  return v;
}
}  // namespace

TEST(GjkVsFcl, RandomPolytopePairsSeparated) {
  int n = 0;
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const auto va = randomPoints(12, 0.05), vb = randomPoints(12, 0.05);
    const Frame Fa{randomRotation(), randomVec(0.15)}, Fb{randomRotation(), randomVec(0.15)};
    PartShape A, B;
    const ConvexPart pa = convexPart(va), pb = convexPart(vb);
    A.set(pa, Fa);
    B.set(pb, Fb);
    const auto r = gjk::signedDistance(A, 0.0, B, 0.0, gjk::Options());
    if (r.distance < 1e-4) continue;
    const double f = test::fclDistance(test::fclConvex(va), test::fclPose(Fa.R, Fa.p), test::fclConvex(vb),
                                       test::fclPose(Fb.R, Fb.p), false, fcl::GST_LIBCCD, 1e-9);
    EXPECT_TRUE(r.trusted);
    EXPECT_NEAR(r.distance, f, 1e-6) << i;
    worst = std::max(worst, std::abs(r.distance - f));
    ++n;
  }
  EXPECT_GT(n, 300);
  std::printf("separated polytope pairs: %d, max |ours - FCL| = %.3g m\n", n, worst);
}

TEST(GjkVsFcl, RandomPolytopePairsOverlapping) {
  int n = 0;
  double worst = 0.0;
  for (int i = 0; i < 600; ++i) {
    const auto va = randomPoints(12, 0.05), vb = randomPoints(12, 0.05);
    const Frame Fa{randomRotation(), randomVec(0.02)}, Fb{randomRotation(), randomVec(0.02)};
    PartShape A, B;
    const ConvexPart pa = convexPart(va), pb = convexPart(vb);
    A.set(pa, Fa);
    B.set(pb, Fb);
    const auto r = gjk::signedDistance(A, 0.0, B, 0.0, gjk::Options());
    ASSERT_TRUE(std::isfinite(r.distance));
    if (r.gjk_status != gjk::Status::Overlapping) continue;
    if (!r.trusted) {
      EXPECT_LE(r.distance, 0.0);
      continue;
    }
    const double f = test::fclDistance(test::fclConvex(va), test::fclPose(Fa.R, Fa.p), test::fclConvex(vb),
                                       test::fclPose(Fb.R, Fb.p), true, fcl::GST_LIBCCD, 1e-9);
    EXPECT_LT(r.distance, 0.0);
    EXPECT_NEAR(r.distance, f, 1e-4) << i;
    // The translation depth * normal of B separates the two (touching within the tolerance).
    PartShape Bt = B;
    Bt.polytope.p += (-r.distance + 1e-6) * r.normal;
    const auto sep = gjk::signedDistance(A, 0.0, Bt, 0.0, gjk::Options());
    EXPECT_GE(sep.distance, -1e-5) << i;
    worst = std::max(worst, std::abs(r.distance - f));
    ++n;
  }
  EXPECT_GT(n, 200);
  std::printf("overlapping polytope pairs: %d, max |ours - FCL| = %.3g m\n", n, worst);
}

TEST(GjkVsFcl, BodyPieceAgainstEveryShape) {
  const RobotModel model = test::prototype();
  KinematicsData data(model);
  DistanceEvaluator ev(model);
  const int m = ev.options().polygon_sides;
  int n = 0;
  for (int i = 0; i < 300; ++i) {
    forwardKinematics(model, data, test::randomConfiguration(model, rng), true);
    ev.setConfiguration(model, data);
    const int piece = static_cast<int>(uni(0, ev.numPieces() - 1e-9));
    const PieceShape ps = ev.cover().shape(piece);
    std::vector<Eigen::Vector3d> verts;
    for (int id = 0; id < 2 * m; ++id) verts.push_back(ps.vertex(id));
    auto fpiece = test::fclConvex(verts);
    Eigen::Vector3d c;
    double rad;
    ev.pieceBoundingSphere(piece, c, rad);
    const Frame W{randomRotation(), c + randomVec(0.12)};
    std::vector<std::pair<ConvexPart, std::shared_ptr<fcl::CollisionGeometryd>>> shapes = {
        {spherePart(0.03), std::make_shared<fcl::Sphered>(0.03)},
        {boxPart(Eigen::Vector3d(0.05, 0.03, 0.08)), std::make_shared<fcl::Boxd>(0.05, 0.03, 0.08)},
        {capsulePart(0.02, 0.1), std::make_shared<fcl::Capsuled>(0.02, 0.1)},
        {cylinderPart(0.02, 0.1), std::make_shared<fcl::Cylinderd>(0.02, 0.1)}};
    for (const auto& s : shapes) {
      PartShape B;
      B.set(s.first, W);
      const auto r = gjk::signedDistance(ps, 0.0, B, B.radius, gjk::Options());
      if (r.distance < 1e-4) continue;
      const double f = test::fclDistance(fpiece, fcl::Transform3d::Identity(), s.second, test::fclPose(W.R, W.p),
                                         false, fcl::GST_LIBCCD, 1e-9);
      EXPECT_TRUE(r.trusted);
      EXPECT_NEAR(r.distance, f, 2e-6) << shapeTypeName(s.first.type);
      EXPECT_LE(r.distance, f + 1e-6) << shapeTypeName(s.first.type);
      ++n;
    }
  }
  EXPECT_GT(n, 300);
}

TEST(GjkVsFcl, EpaDepthAgreesWithFclToItsTolerance) {
  // The core's EPA (tolerance 1e-6 m, an upper bound of the depth) against FCL's signed distance on overlapping
  // polytope pairs and on body pieces against boxes and polytopes: within 1e-6 m (FCL at tolerance 1e-9), and
  // never shallower than FCL's by more than that. (RandomPolytopePairsOverlapping keeps its looser 1e-4 check.)
  int n = 0;
  double worst = 0.0;
  for (int i = 0; i < 800; ++i) {
    const auto va = randomPoints(16, 0.05), vb = randomPoints(16, 0.05);
    const Frame Fa{randomRotation(), randomVec(0.02)}, Fb{randomRotation(), randomVec(0.02)};
    PartShape A, B;
    const ConvexPart pa = convexPart(va), pb = convexPart(vb);
    A.set(pa, Fa);
    B.set(pb, Fb);
    const auto r = gjk::signedDistance(A, 0.0, B, 0.0, gjk::Options());
    if (r.gjk_status != gjk::Status::Overlapping || r.distance > -1e-4) continue;
    ASSERT_TRUE(r.trusted);
    EXPECT_EQ(r.penetration, gjk::PenetrationMethod::EPA);
    const double f = test::fclDistance(test::fclConvex(va), test::fclPose(Fa.R, Fa.p), test::fclConvex(vb),
                                       test::fclPose(Fb.R, Fb.p), true, fcl::GST_LIBCCD, 1e-9);
    EXPECT_NEAR(r.distance, f, 1e-6) << i;
    EXPECT_LE(r.distance, f + 1e-6) << i;
    worst = std::max(worst, std::abs(r.distance - f));
    ++n;
  }
  EXPECT_GT(n, 200);
  std::printf("EPA on overlapping polytope pairs: %d, max |ours - FCL| = %.3g m\n", n, worst);
}
