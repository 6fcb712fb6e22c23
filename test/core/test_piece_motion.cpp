// The piece-displacement bound behind the tracker's post-check (piece_motion.h): no vertex of a piece moves by more
// than the bound, no (piece, obstacle part) signed distance drops by more than it, and it is not vacuous.
#include <gtest/gtest.h>

#include <random>

#include "continuum_avoidance/core/distance.h"
#include "continuum_avoidance/core/piece_motion.h"
#include "test_util.h"

using namespace continuum_avoidance;

namespace {

/// A random (u, v) configuration with theta_k <= 0.9 theta_max, and a neighbour within `step` per coordinate.
void randomPair(const RobotModel& m, std::mt19937& rng, double step, Eigen::VectorXd& a, Eigen::VectorXd& b) {
  const Eigen::VectorXd q = test::randomConfiguration(m, rng, 0.1);
  a.resize(q.size());
  thetaPhiToUV(q, a);
  a *= 0.9;
  b = a;
  for (int j = 0; j < b.size(); ++j) b[j] += test::uniform(rng, -step, step);
  for (int k = 0; k < m.numSegments(); ++k) {
    const double th = std::hypot(b[2 * k], b[2 * k + 1]), tm = m.segment(k).theta_max;
    if (th > tm) b.segment(2 * k, 2) *= tm / th;
  }
}

Obstacle randomPart(std::mt19937& rng, const Eigen::Vector3d& near, int kind) {
  Obstacle o;
  o.name = "o";
  ConvexPart p;
  if (kind == 0) {
    p.type = ShapeType::Sphere;
    p.radius = test::uniform(rng, 0.01, 0.06);
  } else {
    p.type = ShapeType::Box;
    p.size = Eigen::Vector3d(test::uniform(rng, 0.01, 0.1), test::uniform(rng, 0.01, 0.1), test::uniform(rng, 0.01, 0.1));
    p.pose.R = Eigen::AngleAxisd(test::uniform(rng, 0, M_PI), Eigen::Vector3d::Random().normalized()).toRotationMatrix();
  }
  p.bounding_radius = computePartBoundingRadius(p);
  o.parts.push_back(p);
  o.pose.p = near + Eigen::Vector3d(test::uniform(rng, -0.08, 0.08), test::uniform(rng, -0.08, 0.08),
                                    test::uniform(rng, -0.08, 0.08));
  EXPECT_TRUE(validateObstacle(o).empty());
  return o;
}

}  // namespace

TEST(PieceMotion, NoVertexMovesFartherThanTheBound) {
  const RobotModel model = test::prototype();
  DistanceEvaluator da(model), db(model);
  KinematicsData ka(model), kb(model);
  std::mt19937 rng(7);
  Eigen::VectorXd a, b;
  int checked = 0;
  double worst_ratio = 0.0;  // bound / actual maximum vertex displacement
  for (int trial = 0; trial < 200; ++trial) {
    randomPair(model, rng, trial < 100 ? 0.05 : 1e-4, a, b);
    forwardKinematicsUV(model, ka, a, false);
    forwardKinematicsUV(model, kb, b, false);
    da.setConfiguration(model, ka);
    db.setConfiguration(model, kb);
    for (int i = 0; i < da.numPieces(); ++i) {
      const double bound = pieceDisplacementBound(da.cover().piece(i), db.cover().piece(i));
      const PieceShape sa = da.cover().shape(i), sb = db.cover().shape(i);
      double actual = 0.0;
      for (int id = 0; id < 2 * sa.m; ++id) actual = std::max(actual, (sb.vertex(id) - sa.vertex(id)).norm());
      ASSERT_LE(actual, bound) << "trial " << trial << " piece " << i;
      worst_ratio = std::max(worst_ratio, bound / std::max(actual, 1e-300));
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
  // Not vacuous: within a small factor of the true maximum vertex displacement.
  EXPECT_LT(worst_ratio, 4.0);
}

TEST(PieceMotion, SignedDistancesDropByNoMoreThanTheBound) {
  const RobotModel model = test::prototype();
  DistanceEvaluator da(model), db(model);
  KinematicsData ka(model), kb(model);
  std::mt19937 rng(11);
  Eigen::VectorXd a, b;
  int separated = 0, penetrating = 0, tight = 0;
  for (int trial = 0; trial < 150; ++trial) {
    randomPair(model, rng, 0.03, a, b);
    forwardKinematicsUV(model, ka, a, false);
    forwardKinematicsUV(model, kb, b, false);
    da.setConfiguration(model, ka);
    db.setConfiguration(model, kb);
    const int i = std::uniform_int_distribution<int>(0, da.numPieces() - 1)(rng);
    const std::vector<Obstacle> obs = {randomPart(rng, da.cover().piece(i).sphere_c, trial % 2)};
    const double bound = pieceDisplacementBound(da.cover().piece(i), db.cover().piece(i));
    PairDistance pa, pb;
    da.pairDistance(model, ka, i, obs, 0, 0, 0.0, false, Chart::UV, pa);
    db.pairDistance(model, kb, i, obs, 0, 0, 0.0, false, Chart::UV, pb);
    if (!pa.trusted || !pb.trusted) continue;
    // GJK converges to 1e-9 m on separated pairs; EPA's depth is within 1e-6 m.
    const double tol = pa.distance > 0.0 && pb.distance > 0.0 ? 1e-8 : 2e-6;
    EXPECT_GE(pb.distance, pa.distance - bound - tol) << "trial " << trial;
    EXPECT_GE(pa.distance, pb.distance - pieceDisplacementBound(db.cover().piece(i), da.cover().piece(i)) - tol);
    (pa.distance > 0.0 ? separated : penetrating)++;
    if (pa.distance - pb.distance > 0.3 * bound) ++tight;
  }
  EXPECT_GT(separated, 30);
  EXPECT_GT(penetrating, 10);
  EXPECT_GT(tight, 0);  // some pairs come close to the bound: it is not loose by orders of magnitude
}
