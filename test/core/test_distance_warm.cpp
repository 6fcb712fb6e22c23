// Speed paths of the distance queries must not change the answers: the per-pair warm start (DistanceOptions::
// warm_start) against cold starts on random sequences of nearby configurations (a tracker's pattern) and on jumps;
// the cache's invalidation (another obstacle list, clearWarmStart()); GJK's warm simplex, early stop
// (Options::stop_above) and face closure against plain GJK; the cylinder shortcuts (cap plane, axis segment)
// against plain GJK on the cylinder, in all three contact regimes (lateral surface, cap, rim).
#include <gtest/gtest.h>

#include <random>

#include "continuum_avoidance/core/body_cover.h"
#include "continuum_avoidance/core/distance.h"
#include "continuum_avoidance/core/gjk.h"
#include "continuum_avoidance/core/part_shape.h"
#include "test_util.h"

using namespace continuum_avoidance;

namespace {
std::mt19937 rng(53);
double uni(double a, double b) { return test::uniform(rng, a, b); }
Eigen::Matrix3d randomRotation() { return test::randomRotation(rng); }
Eigen::Vector3d randomVec(double s) { return test::randomVector(rng, s); }

ConvexPart shapeOf(int s) {
  switch (s % 5) {
    case 0: return spherePart(0.03);
    case 1: return boxPart(Eigen::Vector3d(0.06, 0.04, 0.08));
    case 2: return cylinderPart(0.03, 0.1);
    case 3: return capsulePart(0.02, 0.1);
    default: return convexPart({{0, 0, 0}, {0.05, 0, 0}, {0, 0.05, 0}, {0, 0, 0.05}, {0.04, 0.04, 0.04}});
  }
}

/// Obstacles near the body of the configuration in `d` (0-60 mm from a random backbone point's disk).
std::vector<Obstacle> sceneNear(const RobotModel& m, const KinematicsData& d, int n) {
  std::vector<Obstacle> obs;
  for (int k = 0; k < n; ++k) {
    const ConvexPart part = shapeOf(k);
    const Frame F = frameAt(m, d, uni(0.02, m.totalLength()));
    obs.push_back(makeObstacle("o" + std::to_string(k), {part},
                               Frame{randomRotation(), F.p + (0.03 + part.bounding_radius + uni(-0.01, 0.06)) *
                                                                 randomVec(1.0).normalized()}));
  }
  return obs;
}

/// Pairwise comparison of two allPairs results of the same query (different histories or options).
void expectSameAnswers(const DistanceResult& a, const DistanceResult& b, double cutoff, int& exact, int& culled) {
  ASSERT_EQ(a.pairs.size(), b.pairs.size());
  for (size_t i = 0; i < a.pairs.size(); ++i) {
    const PairDistance& x = a.pairs[i];
    const PairDistance& y = b.pairs[i];
    ASSERT_EQ(x.piece, y.piece);
    ASSERT_EQ(x.obstacle, y.obstacle);
    EXPECT_TRUE(std::isfinite(x.distance));
    EXPECT_EQ(x.trusted, y.trusted) << i;
    if (!x.culled && !y.culled) {
      ++exact;
      EXPECT_NEAR(x.distance, y.distance, 1e-9) << i;
    } else {
      ++culled;
      // A culled pair reports a lower bound above the cut-off; the other one's value is then above it too.
      if (x.culled) { EXPECT_GT(x.distance, cutoff); }
      if (y.culled) { EXPECT_GT(y.distance, cutoff); }
      if (x.culled && !y.culled) { EXPECT_LE(x.distance, y.distance + 1e-9); }
      if (y.culled && !x.culled) { EXPECT_LE(y.distance, x.distance + 1e-9); }
    }
  }
}
}  // namespace

TEST(DistanceWarmStart, SameDistancesAsColdStartsOnTrackingSequences) {
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  DistanceOptions cold_opt;
  cold_opt.warm_start = false;
  DistanceEvaluator warm(m), cold(m, cold_opt);
  DistanceResult rw, rc;
  int exact = 0, culled = 0, narrow_pairs = 0;
  for (int seq = 0; seq < 12; ++seq) {
    Eigen::VectorXd x(6), dir(6);
    thetaPhiToUV(test::randomConfiguration(m, rng), x);
    for (int j = 0; j < 6; ++j) dir[j] = uni(-1, 1);
    forwardKinematicsUV(m, d, x, true);
    const std::vector<Obstacle> obs = sceneNear(m, d, 5);
    for (int step = 0; step < 30; ++step) {
      // Mostly 1 mrad steps (an SLSQP step's evaluations), sometimes a 0.2 rad jump.
      x += (step % 10 == 9 ? 0.2 : 1e-3) * dir;
      forwardKinematicsUV(m, d, x, true);
      warm.setConfiguration(m, d);
      cold.setConfiguration(m, d);
      warm.allPairs(m, d, obs, 0.0, true, Chart::UV, rw);
      cold.allPairs(m, d, obs, 0.0, true, Chart::UV, rc);
      expectSameAnswers(rw, rc, warm.options().broad_phase_cutoff, exact, culled);
      EXPECT_NEAR(rw.min_distance, rc.min_distance, 1e-9);
      // The tracker's pattern: one PairDistance buffer shared by all candidate pairs.
      PairDistance pw, pc;
      for (size_t i = 0; i < rw.pairs.size(); i += 7) {
        const PairDistance& p = rw.pairs[i];
        warm.pairDistance(m, d, p.piece, obs, p.obstacle, p.part, 0.0, true, Chart::UV, pw);
        cold.pairDistance(m, d, p.piece, obs, p.obstacle, p.part, 0.0, true, Chart::UV, pc);
        EXPECT_NEAR(pw.distance, pc.distance, 1e-9);
        EXPECT_FALSE(pw.culled);
        ++narrow_pairs;
      }
    }
  }
  EXPECT_GT(exact, 2000);
  EXPECT_GT(culled, 2000);
  EXPECT_GT(narrow_pairs, 2000);
}

TEST(DistanceWarmStart, CacheIsInvalidatedByAnotherObstacleListAndByClear) {
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  for (int trial = 0; trial < 10; ++trial) {
    forwardKinematics(m, d, test::randomConfiguration(m, rng), true);
    const std::vector<Obstacle> a = sceneNear(m, d, 3), b = sceneNear(m, d, 3);
    DistanceEvaluator used(m), fresh(m);
    used.setConfiguration(m, d);
    fresh.setConfiguration(m, d);
    DistanceResult r1, r2, tmp;
    used.allPairs(m, d, a, 0.0, true, Chart::UV, tmp);  // fills the cache for list a
    used.allPairs(m, d, b, 0.0, true, Chart::UV, r1);   // another list: must start cold
    fresh.allPairs(m, d, b, 0.0, true, Chart::UV, r2);
    ASSERT_EQ(r1.pairs.size(), r2.pairs.size());
    for (size_t i = 0; i < r1.pairs.size(); ++i) {
      EXPECT_EQ(r1.pairs[i].distance, r2.pairs[i].distance) << i;  // bit-identical: the same (cold) computation
      EXPECT_EQ(r1.pairs[i].culled, r2.pairs[i].culled);
    }
    // The same list again: warm, equal within the tolerance; after clearWarmStart(): cold again, bit-identical.
    DistanceResult r3, r4;
    used.allPairs(m, d, b, 0.0, true, Chart::UV, r3);
    int e = 0, c = 0;
    expectSameAnswers(r3, r2, used.options().broad_phase_cutoff, e, c);
    used.clearWarmStart();
    used.allPairs(m, d, b, 0.0, true, Chart::UV, r4);
    for (size_t i = 0; i < r4.pairs.size(); ++i) EXPECT_EQ(r4.pairs[i].distance, r2.pairs[i].distance) << i;
  }
}

TEST(GjkSpeedPaths, WarmSimplexStopAboveAndFaceClosureAgreeWithPlainGjk) {
  // Piece against box / cylinder / polytope parts at random poses: a warm simplex from a nearby pose's
  // directions, or from random directions, gives the cold distance; stop_above stops with a lower bound above the
  // limit (never above the distance); face closure gives the plain distance.
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  BodyCover cover(m, 12, 24);
  int warm_n = 0, bounded = 0, closures = 0;
  for (int trial = 0; trial < 600; ++trial) {
    forwardKinematics(m, d, test::randomConfiguration(m, rng), true);
    cover.update(m, d);
    const int piece = static_cast<int>(uni(0, cover.numPieces() - 1e-9));
    const BodyPiece& bp = cover.piece(piece);
    const ConvexPart part = shapeOf(1 + trial % 4);  // box, cylinder, capsule, polytope
    const Frame pose{randomRotation(), bp.sphere_c + (bp.sphere_r + part.bounding_radius + uni(0.0, 0.05)) *
                                                        randomVec(1.0).normalized()};
    PartShape B;
    B.set(part, pose);
    const gjk::Options o;
    const gjk::Result cold = gjk::distance(cover.shape(piece), B, B.center() - bp.sphere_c, o);
    if (cold.status != gjk::Status::Separated) continue;
    // Warm: directions of the same pair's result at a slightly moved obstacle; and random directions.
    PartShape B2;
    B2.set(part, Frame{pose.R, pose.p + randomVec(0.002)});
    const gjk::Result prev = gjk::distance(cover.shape(piece), B2, B2.center() - bp.sphere_c, o);
    const Eigen::Vector3d rnd[3] = {randomVec(1.0), randomVec(1.0), randomVec(1.0)};
    for (const Eigen::Vector3d* w : {prev.dirs, rnd}) {
      const int n = w == rnd ? 3 : prev.size;
      const gjk::Result g = gjk::distance(cover.shape(piece), B, Eigen::Vector3d::UnitX(), o, w, n);
      ASSERT_EQ(g.status, gjk::Status::Separated);
      EXPECT_NEAR(g.distance, cold.distance, 1e-9);
      EXPECT_LE(g.distance, g.upper);
      EXPECT_NEAR((g.point_b - g.point_a).norm(), g.upper, 1e-12);
      ++warm_n;
    }
    gjk::Options so = o;
    so.stop_above = 0.5 * cold.distance;
    const gjk::Result s = gjk::distance(cover.shape(piece), B, B.center() - bp.sphere_c, so);
    if (s.bounded) {
      ++bounded;
      EXPECT_GT(s.distance, so.stop_above);
      EXPECT_LE(s.distance, cold.distance + 1e-12);
    } else {
      EXPECT_NEAR(s.distance, cold.distance, 1e-9);
    }
    gjk::Options fo = o;
    fo.face_closure = true;
    const gjk::Result f = gjk::distance(cover.shape(piece), B, B.center() - bp.sphere_c, fo);
    ASSERT_EQ(f.status, gjk::Status::Separated);
    EXPECT_NEAR(f.distance, cold.distance, 1e-9);
    EXPECT_LE(f.distance, f.upper);
    EXPECT_NEAR((f.point_b - f.point_a).norm(), f.upper, 1e-12);  // witnesses: a point of each shape that far apart
    closures += f.iterations < cold.iterations;
  }
  EXPECT_GT(warm_n, 800);
  EXPECT_GT(bounded, 100);
  EXPECT_GT(closures, 20);
}

TEST(DistanceCylinder, ShortcutsAgreeWithGjkOnTheCylinderInEveryRegime) {
  // pairDistance on cylinders (cap-plane and axis shortcuts, face closure) against plain GJK on the cylinder's
  // support function; the regime is classified from the reference witness on the cylinder.
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  DistanceOptions opt;
  opt.warm_start = false;
  DistanceEvaluator ev(m, opt);
  int lateral = 0, cap = 0, rim = 0;
  PairDistance pd;
  for (int trial = 0; trial < 3000; ++trial) {
    forwardKinematics(m, d, test::randomConfiguration(m, rng), true);
    ev.setConfiguration(m, d);
    const int piece = static_cast<int>(uni(0, ev.numPieces() - 1e-9));
    Eigen::Vector3d c;
    double rad;
    ev.pieceBoundingSphere(piece, c, rad);
    const double r = uni(0.005, 0.05), h = uni(0.01, 0.2);
    const ConvexPart part = cylinderPart(r, h);
    const std::vector<Obstacle> obs = {makeObstacle(
        "c", {part}, Frame{randomRotation(), c + (rad + part.bounding_radius + uni(-0.02, 0.05)) * randomVec(1.0).normalized()})};
    ev.pairDistance(m, d, piece, obs, 0, 0, 0.0, true, Chart::UV, pd);
    PartShape B;
    B.set(part, obs[0].pose);
    const gjk::SignedResult ref = gjk::signedDistance(ev.cover().shape(piece), 0.0, B, 0.0, gjk::Options());
    ASSERT_TRUE(std::isfinite(pd.distance));
    if (ref.distance <= 1e-6) {
      EXPECT_LE(pd.distance, 1e-6);
      continue;
    }
    ASSERT_TRUE(pd.trusted);
    EXPECT_NEAR(pd.distance, ref.distance, 1e-8) << trial;
    // Witnesses: on the cylinder, and as far apart as the distance.
    const Eigen::Vector3d rel = pd.point_on_obstacle - B.cylinder.p;
    const Eigen::Vector3d ax = B.cylinder.R.col(2);
    const double z = rel.dot(ax), rho = (rel - z * ax).norm();
    EXPECT_LE(std::abs(z), 0.5 * h + 1e-9);
    EXPECT_LE(rho, r + 1e-9);
    EXPECT_NEAR((pd.point_on_obstacle - pd.point_on_body).norm(), pd.distance, 1e-8);
    EXPECT_NEAR(pd.normal.norm(), 1.0, 1e-12);
    const Eigen::Vector3d rr = ref.point_b - B.cylinder.p;
    const double zr = std::abs(rr.dot(ax)), rhor = (rr - rr.dot(ax) * ax).norm();
    if (zr < 0.5 * h - 1e-6) ++lateral;
    else if (rhor < r - 1e-6) ++cap;
    else ++rim;
  }
  std::printf("cylinder regimes: lateral %d, cap %d, rim %d\n", lateral, cap, rim);
  EXPECT_GT(lateral, 100);
  EXPECT_GT(cap, 100);
  EXPECT_GT(rim, 100);
}
