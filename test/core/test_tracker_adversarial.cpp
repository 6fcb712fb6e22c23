// Adversarial checks of the tracker's accepted steps (session 2 review of the post-check bounds, the bending rows
// left out of the NLP, the hard grown margin and candidate_cutoff): random scenes with composite, fast and suddenly
// appearing obstacles, large step bounds, coarse covers and starts at the bending limit. Every accepted step is
// compared against checkers that share nothing with the tracker's post-check:
// - the exact-tube checker (exact_checker.h) for every step that is not a recovery: clearance >= safety margin;
// - a fresh distance evaluator without broad phase (every pair by the narrow phase) for every accepted step: the
//   cover's minimum clearance is at least min(safety margin, its minimum at the start) (the per-pair rules imply it);
// - the limits (bending, step box, tip speed) recomputed from the returned configuration;
// - the reported min_clearance is a lower bound of the exact clearance.
#include <gtest/gtest.h>

#include <random>

#include "continuum_avoidance/core/distance.h"
#include "continuum_avoidance/core/piece_motion.h"
#include "continuum_avoidance/core/tracker.h"
#include "exact_checker.h"
#include "test_util.h"

using namespace continuum_avoidance;

namespace {

ConvexPart randomShape(std::mt19937& rng, double scale) {
  ConvexPart p;
  switch (std::uniform_int_distribution<int>(0, 3)(rng)) {
    case 0:
      p.type = ShapeType::Sphere;
      p.radius = test::uniform(rng, 0.2, 1.0) * scale;
      break;
    case 1:
      p.type = ShapeType::Box;
      p.size = scale * Eigen::Vector3d(test::uniform(rng, 0.1, 1.5), test::uniform(rng, 0.1, 1.5),
                                       test::uniform(rng, 0.1, 1.5));
      break;
    case 2:
      p.type = ShapeType::Cylinder;
      p.radius = test::uniform(rng, 0.1, 0.8) * scale;
      p.height = test::uniform(rng, 0.2, 2.0) * scale;
      break;
    default:
      p.type = ShapeType::Capsule;
      p.radius = test::uniform(rng, 0.1, 0.6) * scale;
      p.height = test::uniform(rng, 0.2, 2.0) * scale;
      break;
  }
  p.pose.R = test::randomRotation(rng);
  p.bounding_radius = computePartBoundingRadius(p);
  return p;
}

/// A random obstacle near `near`: 1 to 3 parts (composite), static, linear (up to `vmax`) toward `toward`, or
/// oscillating.
Obstacle randomObstacle(std::mt19937& rng, const Eigen::Vector3d& near, const Eigen::Vector3d& toward, double vmax,
                        int id) {
  Obstacle o;
  o.name = "o" + std::to_string(id);
  const int parts = std::uniform_int_distribution<int>(1, 3)(rng);
  for (int k = 0; k < parts; ++k) {
    ConvexPart p = randomShape(rng, 0.05);
    if (k > 0) p.pose.p = test::randomVector(rng, 0.04);
    o.parts.push_back(p);
  }
  o.composite = parts > 1;
  o.pose.p = near;
  o.pose.R = test::randomRotation(rng);
  const int motion = std::uniform_int_distribution<int>(0, 2)(rng);
  if (motion == 1) {
    o.motion.type = MotionModel::Type::Linear;
    const Eigen::Vector3d dir = toward - near;
    o.motion.velocity = dir.norm() > 1e-9 ? Eigen::Vector3d(dir.normalized() * test::uniform(rng, 0.0, vmax))
                                          : Eigen::Vector3d::Zero();
  } else if (motion == 2) {
    o.motion.type = MotionModel::Type::Oscillate;
    o.motion.amplitude = test::randomVector(rng, 0.05);
    o.motion.frequency = test::uniform(rng, 0.2, 2.0);
    o.motion.phase = test::uniform(rng, 0.0, 2 * M_PI);
  }
  EXPECT_TRUE(validateObstacle(o).empty()) << o.name;
  return o;
}

/// Minimum cover clearance over every (piece, part) pair by the narrow phase (no broad phase): an independent
/// evaluator (its own cover and GJK state).
double coverMin(const RobotModel& model, DistanceEvaluator& ev, const Eigen::VectorXd& q,
                const std::vector<Obstacle>& obs, double t) {
  KinematicsData kd(model);
  forwardKinematics(model, kd, q, false);
  ev.setConfiguration(model, kd);
  DistanceResult r;
  ev.allPairs(model, kd, obs, t, false, Chart::UV, r);
  double m = HUGE_VAL;
  for (const PairDistance& p : r.pairs) {
    EXPECT_FALSE(p.culled);
    m = std::min(m, p.distance);
  }
  return m;
}

struct Stats {
  int steps = 0, accepted = 0, recovering = 0, held = 0, blocked = 0, appeared = 0, near_limit = 0;
};

/// One random run; returns the statistics; every violation is an EXPECT failure naming the run and the step.
Stats randomRun(unsigned seed, int steps) {
  Stats st;
  std::mt19937 rng(seed);
  const RobotModel model = test::prototype();
  TrackerOptions opt;
  opt.max_time = 1.0;  // evaluation cap only: the load of the machine must not change the run
  const double steps_choice[] = {0.02, 0.05, 0.3, 1.0};
  opt.max_step = steps_choice[std::uniform_int_distribution<int>(0, 3)(rng)];
  const int pieces_choice[] = {2, 3, 12};
  opt.distance.pieces_per_segment = pieces_choice[std::uniform_int_distribution<int>(0, 2)(rng)];
  const double cut_choice[] = {0.0, 0.005, 0.015, 0.03};
  opt.candidate_cutoff = cut_choice[std::uniform_int_distribution<int>(0, 3)(rng)];
  opt.safety_margin = std::uniform_int_distribution<int>(0, 3)(rng) == 0 ? 0.001 : 0.005;
  opt.max_tip_speed = test::uniform(rng, 0.2, 3.0);
  opt.finite_difference_gradients = std::uniform_int_distribution<int>(0, 3)(rng) == 0;
  const bool region_mode = std::uniform_int_distribution<int>(0, 3)(rng) == 0;
  Tracker tr(model, opt);

  // Start: some segments at (or next to) the bending limit.
  Eigen::VectorXd q = test::randomConfiguration(model, rng);
  for (int k = 0; k < model.numSegments(); ++k)
    if (std::uniform_int_distribution<int>(0, 2)(rng) == 0) q[2 * k] = model.segment(k).theta_max;
  tr.reset(q);
  KinematicsData kd(model);
  forwardKinematics(model, kd, q, false);

  // Obstacles near the body, outside the margin at the start (a start in collision is tested elsewhere).
  std::vector<Obstacle> obs;
  for (int tries = 0; tries < 40 && obs.size() < 4; ++tries) {
    const double s = test::uniform(rng, 0.0, model.totalLength());
    const Frame F = frameAt(model, kd, s);
    const Eigen::Vector3d dir = test::randomVector(rng, 1.0).normalized();
    const Eigen::Vector3d at = F.p + dir * test::uniform(rng, 0.06, 0.15);
    Obstacle o = randomObstacle(rng, at, F.p, 0.6, static_cast<int>(obs.size()));
    std::vector<Obstacle> one = {o};
    if (test::exactMinClearance(model, q, one, 0.0, 0.002) > opt.safety_margin + 0.01) obs.push_back(o);
  }
  DistanceOptions dopt = opt.distance;
  dopt.broad_phase_cutoff = 1e9;  // no culling: every pair by the narrow phase
  DistanceEvaluator ev(model, dopt);

  Eigen::Vector3d target = kd.tip().p;
  const int appear_at = std::uniform_int_distribution<int>(10, steps - 10)(rng);
  for (int i = 1; i <= steps; ++i) {
    const double t = i * opt.dt;
    if (i % 15 == 1) target = kd.tip().p + test::randomVector(rng, 0.15);
    if (i == appear_at) {
      // An obstacle appears next to the body (between 0 and 3 margins from its surface, or touching it).
      KinematicsData kq(model);
      forwardKinematics(model, kq, tr.configuration(), false);
      const double s = test::uniform(rng, 0.0, model.totalLength());
      const Frame F = frameAt(model, kq, s);
      Obstacle o;
      o.name = "appeared";
      ConvexPart p;
      p.type = ShapeType::Sphere;
      p.radius = 0.02;
      p.bounding_radius = 0.02;
      o.parts.push_back(p);
      const double r = model.segment(model.segmentAt(s)).disk_radius;
      const Eigen::Vector3d side = F.R.col(0) * std::cos(test::uniform(rng, 0, 2 * M_PI)) +
                                   F.R.col(1) * std::sin(test::uniform(rng, 0, 2 * M_PI));
      o.pose.p = F.p + side.normalized() * (r + 0.02 + test::uniform(rng, 0.0, 3.0 * opt.safety_margin));
      obs.push_back(o);
      ++st.appeared;
    }
    const Eigen::VectorXd q_prev = tr.configuration();
    const double start_cover = obs.empty() ? HUGE_VAL : coverMin(model, ev, q_prev, obs, t);
    KinematicsData kp(model);
    forwardKinematics(model, kp, q_prev, false);
    Region region;
    region.center = target;
    region.size = Eigen::Vector3d(0.06, 0.06, 0.06);
    const StepResult r = region_mode ? tr.stepRegion(region, obs, t) : tr.step(target, obs, t);
    ++st.steps;
    const std::string where = "seed " + std::to_string(seed) + " step " + std::to_string(i) + " (" +
                              trackStatusName(r.status) + ": " + r.message + ")";
    EXPECT_NE(r.status, TrackStatus::INVALID_INPUT) << where;
    if (r.status == TrackStatus::INVALID_INPUT) return st;
    if (r.status == TrackStatus::HOLD) {
      ++st.held;
      EXPECT_EQ(r.q, q_prev) << where;
      continue;
    }
    ++st.accepted;
    if (r.status == TrackStatus::RECOVERING) ++st.recovering;
    if (r.status == TrackStatus::BLOCKED) ++st.blocked;
    // Limits, from the configuration alone.
    Eigen::VectorXd a(q_prev.size()), b(q_prev.size());
    thetaPhiToUV(q_prev, a);
    thetaPhiToUV(r.q, b);
    EXPECT_LE((b - a).cwiseAbs().maxCoeff(), opt.max_step + 1e-9) << where;
    for (int k = 0; k < model.numSegments(); ++k) {
      const double th = std::hypot(b[2 * k], b[2 * k + 1]);
      EXPECT_LE(th, model.segment(k).theta_max + 1e-9) << where << " segment " << k;
      if (th > model.segment(k).theta_max - 1e-3) ++st.near_limit;
    }
    forwardKinematics(model, kd, r.q, false);
    EXPECT_LE((kd.tip().p - kp.tip().p).norm(), opt.max_tip_speed * opt.dt * (1 + 1e-6) + 1e-9) << where;
    if (obs.empty()) continue;
    // Clearance: the cover by an independent evaluator, then the exact tube.
    const double end_cover = coverMin(model, ev, r.q, obs, t);
    EXPECT_GE(end_cover, std::min(opt.safety_margin, start_cover) - 2e-6)
        << where << ": cover clearance " << end_cover << " from " << start_cover;
    const double exact = test::exactMinClearance(model, r.q, obs, t);
    EXPECT_LE(r.min_clearance, exact + 1e-6) << where;
    if (r.status != TrackStatus::RECOVERING) {
      EXPECT_GE(exact, opt.safety_margin - 1e-9) << where;
    }
  }
  return st;
}

}  // namespace

TEST(TrackerAdversarial, RandomScenesKeepEveryAcceptedStepClearAndWithinTheLimits) {
  Stats all;
  for (unsigned seed = 1; seed <= 32; ++seed) {
    const Stats s = randomRun(seed, 60);
    all.steps += s.steps;
    all.accepted += s.accepted;
    all.recovering += s.recovering;
    all.held += s.held;
    all.blocked += s.blocked;
    all.appeared += s.appeared;
    all.near_limit += s.near_limit;
    if (HasFatalFailure()) return;
  }
  RecordProperty("steps", all.steps);
  RecordProperty("recovering", all.recovering);
  RecordProperty("held", all.held);
  RecordProperty("blocked", all.blocked);
  std::printf("steps %d accepted %d recovering %d held %d blocked %d appeared %d near_limit %d\n", all.steps,
              all.accepted, all.recovering, all.held, all.blocked, all.appeared, all.near_limit);
  // The runs did exercise what they are meant to: obstacles in the way, and the bending limit.
  EXPECT_GT(all.accepted, all.steps / 2);
  EXPECT_GT(all.blocked, 0);
  EXPECT_GT(all.near_limit, 0);
}

// The grown margin must cover the obstacle's motion over the whole next period, not only its speed at t: an
// oscillating ball accelerates toward the body (|v(t)| dt underestimates the displacement by up to
// 0.5 |A| (2 pi f)^2 dt^2, here 1.5 mm), and a waypoint obstacle at rest until t0 = 0.105 s starts to move within
// the period [0.10, 0.11] (the step at t = 0.10 sees no velocity: 2 mm unaccounted for).
// Property (as in TrackerPostCheck.PushingBallIsKeptAtTheGrownMargin): every step that is not a recovery leaves
// the body's cover (an independent evaluator) at least the safety margin from the obstacle one period later, and
// no step starts inside the margin.
TEST(TrackerAdversarial, GrownMarginCoversTheObstacleMotionOverThePeriod) {
  const RobotModel model = test::prototype();
  TrackerOptions opt;
  opt.max_time = 1.0;
  DistanceOptions dopt = opt.distance;
  dopt.broad_phase_cutoff = 1e9;
  DistanceEvaluator ev(model, dopt);
  for (int kind = 0; kind < 2; ++kind) {
    Obstacle ball;
    ball.name = kind == 0 ? "oscillating" : "waypoints";
    ConvexPart p;
    p.type = ShapeType::Sphere;
    p.radius = 0.04;
    p.bounding_radius = 0.04;
    ball.parts.push_back(p);
    if (kind == 0) {
      ball.pose.p = Eigen::Vector3d(0.032 + 0.04 + 0.02, 0.0, 0.3);
      ball.motion.type = MotionModel::Type::Oscillate;
      ball.motion.amplitude = Eigen::Vector3d(-0.03, 0.0, 0.0);
      ball.motion.frequency = 5.0;
    } else {
      // At rest 6 mm from the body until 0.105 s, then 0.4 m/s toward it.
      ball.pose.p = Eigen::Vector3d(0.032 + 0.04 + 0.006, 0.0, 0.3);
      ball.motion.type = MotionModel::Type::Waypoints;
      ball.motion.times = {0.105, 0.2};
      ball.motion.positions = {ball.pose.p, ball.pose.p + Eigen::Vector3d(-0.038, 0.0, 0.0)};
    }
    ASSERT_TRUE(validateObstacle(ball).empty()) << ball.name;
    const std::vector<Obstacle> obs = {ball};
    Tracker tr(model, opt);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
    tr.reset(q);
    KinematicsData kd(model);
    forwardKinematics(model, kd, q, false);
    const Eigen::Vector3d target = kd.tip().p;
    int short_of_next = 0, recovering = 0;
    double worst = HUGE_VAL;
    for (int i = 1; i <= 40; ++i) {
      const double t = 0.01 * i;
      const StepResult r = tr.step(target, obs, t);
      ASSERT_NE(r.status, TrackStatus::HOLD) << ball.name << " step " << i << ": " << r.message;
      if (r.status == TrackStatus::RECOVERING) {
        ++recovering;
        continue;
      }
      const double next = coverMin(model, ev, r.q, obs, t + opt.dt);
      worst = std::min(worst, next);
      if (next < opt.safety_margin - 2e-6) ++short_of_next;
    }
    std::printf("%s: worst cover clearance one period later %.6f m, %d short, %d recovering\n", ball.name.c_str(),
                worst, short_of_next, recovering);
    EXPECT_EQ(short_of_next, 0) << ball.name << ": worst cover clearance one period later " << worst;
    EXPECT_EQ(recovering, 0) << ball.name;
  }
}

// The piece-displacement bound of the post-check far from where test_piece_motion samples it: steps up to 1 rad per
// coordinate, bends up to theta_max (the grown radius changes most), 2 pieces per segment, near-straight segments
// whose phi swings (the cross-section frames turn). No vertex, and no convex combination of the vertices (any point
// of the hull, matched with the same combination at the other configuration), moves by more than the bound, and no
// signed distance to a random part drops by more than it (in both directions).
TEST(TrackerAdversarial, PieceDisplacementBoundHoldsForLargeStepsAndCoarseCovers) {
  const RobotModel model = test::prototype();
  std::mt19937 rng(3);
  int checked = 0, pairs = 0;
  for (int k : {2, 3}) {
    DistanceOptions dopt;
    dopt.pieces_per_segment = k;
    dopt.broad_phase_cutoff = 1e9;
    DistanceEvaluator da(model, dopt), db(model, dopt);
    KinematicsData ka(model), kb(model);
    for (int trial = 0; trial < 200; ++trial) {
      Eigen::VectorXd qa = test::randomConfiguration(model, rng, 0.2), a(6), b(6);
      if (trial % 3 == 0) qa[2 * (trial % model.numSegments())] = model.segment(0).theta_max;
      thetaPhiToUV(qa, a);
      const double step = trial % 2 ? 1.0 : 1e-3;
      b = a;
      for (int j = 0; j < 6; ++j) b[j] += test::uniform(rng, -step, step);
      for (int s = 0; s < model.numSegments(); ++s) {
        const double th = std::hypot(b[2 * s], b[2 * s + 1]), tm = model.segment(s).theta_max;
        if (th > tm) b.segment(2 * s, 2) *= tm / th;
      }
      forwardKinematicsUV(model, ka, a, false);
      forwardKinematicsUV(model, kb, b, false);
      da.setConfiguration(model, ka);
      db.setConfiguration(model, kb);
      for (int i = 0; i < da.numPieces(); ++i) {
        const BodyPiece &pa = da.cover().piece(i), &pb = db.cover().piece(i);
        const double bound = pieceDisplacementBound(pa, pb);
        const PieceShape sa = da.cover().shape(i), sb = db.cover().shape(i);
        // A random convex combination of a's vertices vs the same combination of b's.
        Eigen::Vector3d xa = Eigen::Vector3d::Zero(), xb = Eigen::Vector3d::Zero();
        double wsum = 0.0;
        for (int id = 0; id < 2 * sa.m; ++id) {
          const double w = test::uniform(rng, 0.0, 1.0);
          xa += w * sa.vertex(id);
          xb += w * sb.vertex(id);
          wsum += w;
          ASSERT_LE((sb.vertex(id) - sa.vertex(id)).norm(), bound) << "k " << k << " trial " << trial << " piece " << i;
        }
        ASSERT_LE((xb - xa).norm() / wsum, bound * (1 + 1e-12)) << "k " << k << " trial " << trial;
        ++checked;
      }
      // Signed distances to a part near a random piece.
      const int i = std::uniform_int_distribution<int>(0, da.numPieces() - 1)(rng);
      Obstacle o;
      o.name = "o";
      o.parts.push_back(randomShape(rng, 0.05));
      o.pose.p = da.cover().piece(i).sphere_c + test::randomVector(rng, 0.08);
      const std::vector<Obstacle> obs = {o};
      PairDistance ra, rb;
      da.pairDistance(model, ka, i, obs, 0, 0, 0.0, false, Chart::UV, ra);
      db.pairDistance(model, kb, i, obs, 0, 0, 0.0, false, Chart::UV, rb);
      if (!ra.trusted || !rb.trusted) continue;
      const double tol = ra.distance > 0.0 && rb.distance > 0.0 ? 1e-8 : 2e-6;
      const double bound = pieceDisplacementBound(da.cover().piece(i), db.cover().piece(i));
      EXPECT_GE(rb.distance, ra.distance - bound - tol) << "k " << k << " trial " << trial;
      EXPECT_GE(ra.distance, rb.distance - pieceDisplacementBound(db.cover().piece(i), da.cover().piece(i)) - tol);
      ++pairs;
    }
  }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(pairs, 200);
}

namespace {
/// Reports SUCCESS at a small move that is within every bound and limit but takes the tip out of a small region.
class RegionEscapingSolver : public NlpSolver {
 public:
  NlpCode solve(const NlpProblem& p, std::vector<double>& x, double& f) override {
    x[0] = std::min(p.upper[0], x[0] + 0.005);  // ~2 mm at the tip (the tip-speed bound is 5 mm)
    f = 0.0;
    return NlpCode::SUCCESS;
  }
};
}  // namespace

// Region mode: the region is a hard constraint of the NLP; a solver's "success" outside it must not be accepted.
TEST(TrackerAdversarial, RegionModeRejectsASolverResultOutsideTheRegion) {
  const RobotModel model = test::prototype();
  TrackerOptions opt;
  Tracker tr(model, opt);
  Eigen::VectorXd q(6);
  q << 0.3, 0.0, 0.3, 0.0, 0.3, 0.0;
  tr.reset(q);
  KinematicsData kd(model);
  forwardKinematics(model, kd, q, false);
  Region region;
  region.center = kd.tip().p;
  region.size = Eigen::Vector3d(0.002, 0.002, 0.002);
  tr.setSolver(std::make_shared<RegionEscapingSolver>());
  const StepResult r = tr.stepRegion(region, {}, 0.01);
  forwardKinematics(model, kd, r.q, false);
  const Eigen::Vector3d lo = region.center - 0.5 * region.size, hi = region.center + 0.5 * region.size;
  const Eigen::Vector3d out = (kd.tip().p - kd.tip().p.cwiseMax(lo).cwiseMin(hi));
  EXPECT_LE(out.norm(), 1e-9) << trackStatusName(r.status) << ": " << r.message << "; tip " << kd.tip().p.transpose();
}
