// The IK tracker: convergence, constraint satisfaction, KKT conditions on hand-made cases, every NLopt failure
// path through the solver seam, INVALID_INPUT, recovery, moving obstacles, region mode, tendon strokes.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <random>
#include <stdexcept>

#include "continuum_avoidance/core/tendon_map.h"
#include "continuum_avoidance/core/tracker.h"
#include "exact_checker.h"
#include "test_util.h"

using namespace continuum_avoidance;

namespace {

Obstacle sphere(const std::string& name, const Eigen::Vector3d& c, double r) {
  Obstacle o;
  o.name = name;
  ConvexPart p;
  p.type = ShapeType::Sphere;
  p.radius = r;
  p.bounding_radius = r;
  o.parts.push_back(p);
  o.pose.p = c;
  EXPECT_TRUE(validateObstacle(o).empty());
  return o;
}

Eigen::Vector3d tipOf(const RobotModel& m, const Eigen::VectorXd& q) {
  KinematicsData d(m);
  forwardKinematics(m, d, q, false);
  return d.tip().p;
}

Eigen::VectorXd toUV(const Eigen::VectorXd& q) {
  Eigen::VectorXd uv(q.size());
  thetaPhiToUV(q, uv);
  return uv;
}

/// Every hard constraint of one step, checked from the outside (the exact checker for clearance).
void expectStepFeasible(const RobotModel& m, const TrackerOptions& o, const Eigen::VectorXd& q_prev,
                        const StepResult& r, const std::vector<Obstacle>& obs, double t) {
  ASSERT_TRUE(r.q.allFinite());
  const Eigen::VectorXd a = toUV(q_prev), b = toUV(r.q);
  EXPECT_LE((b - a).cwiseAbs().maxCoeff(), o.max_step + 1e-9);
  EXPECT_LE((tipOf(m, r.q) - tipOf(m, q_prev)).norm(), o.max_tip_speed * o.dt * (1 + 1e-6) + 1e-9);
  for (int k = 0; k < m.numSegments(); ++k) EXPECT_LE(r.q[2 * k], m.segment(k).theta_max + 1e-9);
  if (!obs.empty()) {
    const double clear = test::exactMinClearance(m, r.q, obs, t);
    EXPECT_GE(clear, o.safety_margin) << trackStatusName(r.status);
    // The tracker's own figure is a lower bound of the exact one (pieces contain the tube).
    EXPECT_LE(r.min_clearance, clear + 1e-6);
  }
}

/// Options for deterministic tests: the evaluation cap, not the wall clock, bounds each step (a loaded machine must
/// not change the results).
TrackerOptions testOptions() {
  TrackerOptions o;
  o.max_time = 1.0;
  return o;
}

class TrackerTest : public ::testing::Test {
 protected:
  RobotModel model = test::prototype();
  TrackerOptions opt = testOptions();
  std::mt19937 rng{2024};
  std::vector<Obstacle> none;
};

/// A solver that fails in a chosen way, optionally after visiting a feasible point through the callbacks.
class FailingSolver : public NlpSolver {
 public:
  enum class Mode { NaN, Throw, MaxTime, SuccessViolating, VisitFeasibleThenNaN };
  explicit FailingSolver(Mode m) : mode(m) {}
  Mode mode;
  int calls = 0;
  NlpCode solve(const NlpProblem& p, std::vector<double>& x, double& f) override {
    ++calls;
    switch (mode) {
      case Mode::NaN:
        std::fill(x.begin(), x.end(), std::nan(""));
        f = std::nan("");
        return NlpCode::MAXTIME_REACHED;
      case Mode::Throw:
        throw std::runtime_error("nlopt roundoff-limited");
      case Mode::MaxTime:
        // Half-way garbage: beyond the step bounds.
        for (int j = 0; j < p.n; ++j) x[j] = p.upper[j] + 0.1;
        return NlpCode::MAXTIME_REACHED;
      case Mode::SuccessViolating: {
        // "Success" at a point whose constraints are violated (evaluated so the caller could know).
        for (int j = 0; j < p.n; ++j) x[j] = 0.5 * (p.lower[j] + p.upper[j]) + 0.49 * (p.upper[j] - p.lower[j]);
        return NlpCode::SUCCESS;
      }
      case Mode::VisitFeasibleThenNaN: {
        // Visit a small feasible move, then return NaN.
        std::vector<double> g(p.n), c(p.m), cg(static_cast<size_t>(p.m) * p.n);
        std::vector<double> y = x;
        for (int j = 0; j < p.n; ++j) y[j] = x[j] + 0.1 * (p.upper[j] - x[j]);
        p.objective(y.data(), g.data());
        p.constraints(y.data(), c.data(), cg.data());
        visited = y;
        std::fill(x.begin(), x.end(), std::nan(""));
        return NlpCode::ROUNDOFF_LIMITED;
      }
    }
    return NlpCode::FAILURE;
  }
  std::vector<double> visited;
};

}  // namespace

TEST_F(TrackerTest, ReachableRandomTargetsConvergeFromWarmStart) {
  Tracker tr(model, opt);
  int worst_steps = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q0 = test::randomConfiguration(model, rng);
    Eigen::VectorXd qt = q0;
    std::uniform_real_distribution<double> U(-1, 1);
    for (int j = 0; j < 6; ++j) qt[j] += (j % 2 ? 0.1 : 0.05) * U(rng);
    for (int k = 0; k < 3; ++k) qt[2 * k] = std::clamp(qt[2 * k], 0.0, 2.0);
    const Eigen::Vector3d target = tipOf(model, qt);
    tr.reset(q0);
    StepResult r;
    int steps = 0;
    for (; steps < 50; ++steps) {
      r = tr.step(target, none, 0.01 * steps);
      ASSERT_NE(r.status, TrackStatus::HOLD) << r.message;
      if (r.error < 1e-5) break;
    }
    worst_steps = std::max(worst_steps, steps + 1);
    ASSERT_LT(r.error, 1e-5) << "trial " << trial << " " << trackStatusName(r.status) << " " << r.message;
    EXPECT_EQ(r.status, TrackStatus::TRACKING);
    EXPECT_NEAR((tipOf(model, r.q) - target).norm(), r.error, 1e-12);
  }
  RecordProperty("worst_steps", worst_steps);
}

TEST_F(TrackerTest, EveryStepRespectsStepSpeedAndBendingLimits) {
  opt.max_step = 0.02;
  opt.max_tip_speed = 0.2;
  Tracker tr(model, opt);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q << 0.4, 0.3, 0.4, -1.0, 0.4, 2.0;
  tr.reset(q);
  std::uniform_real_distribution<double> U(-0.3, 0.3);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d target(U(rng), U(rng), 0.2 + std::abs(U(rng)));  // jumps around, some unreachable
    const StepResult r = tr.step(target, none, 0.01 * i);
    expectStepFeasible(model, opt, q, r, none, 0.01 * i);
    q = r.q;
  }
}

TEST_F(TrackerTest, TargetInsideSphereIsBlockedAtKktPoint) {
  // A sphere between the robot and a target inside it: the tip stops at the nearest feasible point, where the
  // objective gradient lies in the cone of the active clearance constraint gradients (KKT), with lambda >= 0.
  const std::vector<Obstacle> obs = {sphere("ball", Eigen::Vector3d(0.2, 0.0, 0.3), 0.04)};
  Tracker tr(model, opt);
  Eigen::VectorXd q(6);
  q << 0.2, 0.0, 0.2, 0.0, 0.2, 0.0;
  tr.reset(q);
  ASSERT_GT(test::exactMinClearance(model, q, obs, 0.0), opt.safety_margin);
  const Eigen::Vector3d target(0.2, 0.0, 0.3);  // the sphere's centre
  StepResult r;
  for (int i = 0; i < 300; ++i) {
    const Eigen::VectorXd qp = tr.configuration();
    r = tr.step(target, obs, 0.0);
    expectStepFeasible(model, opt, qp, r, obs, 0.0);
  }
  EXPECT_EQ(r.status, TrackStatus::BLOCKED) << r.message;
  EXPECT_NEAR(r.min_clearance, opt.safety_margin, 2e-5);
  // KKT at the final point in the (u, v) chart.
  KinematicsData d(model);
  const Eigen::VectorXd uv = toUV(r.q);
  forwardKinematicsUV(model, d, uv, true);
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, 6);
  tipJacobian(model, d, Chart::UV, &J, nullptr);
  const Eigen::VectorXd g = J.transpose() * (d.tip().p - target);
  DistanceEvaluator de(model, opt.distance);
  de.setConfiguration(model, d);
  DistanceResult all;
  de.allPairs(model, d, obs, 0.0, true, Chart::UV, all);
  std::vector<Eigen::VectorXd> active;
  for (const auto& p : all.pairs)
    if (!p.culled && p.distance < opt.safety_margin + 2e-5) active.push_back(-p.gradient);  // grad of c = m - d
  ASSERT_FALSE(active.empty());
  Eigen::MatrixXd A(6, active.size());
  for (size_t i = 0; i < active.size(); ++i) A.col(i) = active[i];
  // g + A lambda = 0 with lambda >= 0.
  const Eigen::VectorXd lambda = A.colPivHouseholderQr().solve(-g);
  const double residual = (g + A * lambda).norm() / g.norm();
  EXPECT_LT(residual, 2e-2) << "g = " << g.transpose();
  EXPECT_GT(lambda.sum(), 0.0);
}

TEST_F(TrackerTest, UnreachableTargetEndsUnreachableAtBendingLimitOrWorkspaceBoundary) {
  Tracker tr(model, opt);
  Eigen::VectorXd q(6);
  q << 0.3, 0.0, 0.3, 0.0, 0.3, 0.0;
  tr.reset(q);
  StepResult r;
  for (int i = 0; i < 400; ++i) r = tr.step(Eigen::Vector3d(0.0, 0.0, 0.8), none, 0.01 * i);
  EXPECT_EQ(r.status, TrackStatus::UNREACHABLE) << r.message;
  EXPECT_NEAR(r.error, 0.8 - 0.45, 1e-3);  // the nearest reachable point is the straight tip
}

TEST_F(TrackerTest, SolverFailuresNeverMoveTheRobot) {
  const std::vector<Obstacle> obs = {sphere("ball", Eigen::Vector3d(0.2, 0.0, 0.3), 0.04)};
  for (auto mode : {FailingSolver::Mode::NaN, FailingSolver::Mode::Throw, FailingSolver::Mode::MaxTime,
                    FailingSolver::Mode::SuccessViolating}) {
    Tracker tr(model, opt);
    Eigen::VectorXd q(6);
    q << 0.2, 0.0, 0.2, 0.0, 0.2, 0.0;
    tr.reset(q);
    auto solver = std::make_shared<FailingSolver>(mode);
    tr.setSolver(solver);
    const StepResult r = tr.step(Eigen::Vector3d(0.2, 0.0, 0.3), obs, 0.0);
    EXPECT_EQ(r.status, TrackStatus::HOLD) << static_cast<int>(mode) << " " << r.message;
    EXPECT_EQ((r.q - q).norm(), 0.0);
    EXPECT_EQ((tr.configuration() - q).norm(), 0.0);
    EXPECT_FALSE(r.message.empty());
    EXPECT_GE(solver->calls, 1);
  }
}

TEST_F(TrackerTest, SolverFailureFallsBackToBestFeasibleIterate) {
  Tracker tr(model, opt);
  Eigen::VectorXd q(6);
  q << 0.2, 0.0, 0.2, 0.0, 0.2, 0.0;
  tr.reset(q);
  auto solver = std::make_shared<FailingSolver>(FailingSolver::Mode::VisitFeasibleThenNaN);
  tr.setSolver(solver);
  const Eigen::Vector3d target = tipOf(model, q) + Eigen::Vector3d(0.002, 0.0, 0.0);
  const StepResult r = tr.step(target, none, 0.0);
  EXPECT_NE(r.status, TrackStatus::HOLD) << r.message;
  EXPECT_NE(r.message.find("best feasible iterate"), std::string::npos) << r.message;
  Eigen::VectorXd uv = toUV(r.q);
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(uv[j], solver->visited[j], 1e-12);
  expectStepFeasible(model, opt, q, r, none, 0.0);
}

TEST_F(TrackerTest, InvalidInputChangesNothing) {
  Obstacle bad = sphere("bad", Eigen::Vector3d(0.2, 0, 0.3), 0.05);
  bad.parts[0].radius = std::nan("");
  Obstacle neg = sphere("neg", Eigen::Vector3d(0.2, 0, 0.3), 0.05);
  neg.parts[0].radius = -0.1;
  Obstacle nanpose = sphere("nanpose", Eigen::Vector3d(0.2, 0, 0.3), 0.05);
  nanpose.pose.p.x() = std::numeric_limits<double>::infinity();
  Obstacle empty = sphere("empty", Eigen::Vector3d(0.2, 0, 0.3), 0.05);
  empty.parts.clear();
  Tracker tr(model, opt);
  Eigen::VectorXd q(6);
  q << 0.2, 0.1, 0.2, 0.0, 0.2, 0.0;
  tr.reset(q);
  const Eigen::Vector3d good(0.05, 0.0, 0.4);
  struct Case {
    Eigen::Vector3d target;
    std::vector<Obstacle> obs;
    double t;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {Eigen::Vector3d(std::nan(""), 0, 0.3), {}, 0.0, "target"},
      {Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0.3), {}, 0.0, "target"},
      {good, {bad}, 0.0, "bad"},
      {good, {neg}, 0.0, "neg"},
      {good, {nanpose}, 0.0, "nanpose"},
      {good, {empty}, 0.0, "empty"},
      {good, {}, std::nan(""), "time"},
  };
  for (const auto& c : cases) {
    const StepResult r = tr.step(c.target, c.obs, c.t);
    EXPECT_EQ(r.status, TrackStatus::INVALID_INPUT) << c.needle;
    EXPECT_NE(r.message.find(c.needle), std::string::npos) << r.message;
    EXPECT_EQ((tr.configuration() - q).norm(), 0.0);
    EXPECT_EQ((r.q - q).norm(), 0.0);
  }
  Region region;
  region.center = Eigen::Vector3d(0, 0, 0.4);
  region.size = Eigen::Vector3d(0.1, -0.1, 0.1);
  EXPECT_EQ(tr.stepRegion(region, none, 0.0).status, TrackStatus::INVALID_INPUT);
  // And tracking still works afterwards.
  EXPECT_NE(tr.step(good, none, 0.0).status, TrackStatus::INVALID_INPUT);
}

TEST_F(TrackerTest, StartInCollisionRecoversClearanceFirst) {
  Tracker tr(model, opt);
  Eigen::VectorXd q(6);
  q << 0.2, 0.0, 0.2, 0.0, 0.2, 0.0;
  tr.reset(q);
  KinematicsData d(model);
  forwardKinematics(model, d, q, false);
  // A sphere that overlaps the middle of the body.
  const Frame mid = frameAt(model, d, 0.22);
  const std::vector<Obstacle> obs = {sphere("intruder", mid.p + mid.R * Eigen::Vector3d(0.05, 0.0, 0.0), 0.03)};
  ASSERT_LT(test::exactMinClearance(model, q, obs, 0.0), 0.0);
  const Eigen::Vector3d target = d.tip().p;
  bool recovered = false;
  double prev = -HUGE_VAL;
  int recovering_steps = 0;
  for (int i = 0; i < 200 && !recovered; ++i) {
    const StepResult r = tr.step(target, obs, 0.0);
    ASSERT_NE(r.status, TrackStatus::INVALID_INPUT);
    ASSERT_NE(r.status, TrackStatus::HOLD) << r.message;
    // The tracker's clearance never gets worse during a recovery, and it is conservative.
    if (r.status == TrackStatus::RECOVERING) {
      EXPECT_GE(r.min_clearance, prev - 1e-7) << "step " << i << " made clearance worse";
    }
    EXPECT_LE(r.min_clearance, test::exactMinClearance(model, r.q, obs, 0.0) + 1e-6);
    if (r.status == TrackStatus::RECOVERING) {
      EXPECT_FALSE(r.message.empty());
      ++recovering_steps;
    } else {
      EXPECT_GE(test::exactMinClearance(model, r.q, obs, 0.0), opt.safety_margin);
      recovered = true;
    }
    prev = r.min_clearance;
  }
  EXPECT_TRUE(recovered);
  EXPECT_GT(recovering_steps, 0);
}

TEST_F(TrackerTest, MovingObstacleNeverEntersTheMargin) {
  // A ball sweeping through the body at 0.1 m/s; the robot gives way while tracking a fixed target.
  Obstacle ball = sphere("ball", Eigen::Vector3d(0.25, 0.0, 0.25), 0.04);
  ball.motion.type = MotionModel::Type::Linear;
  ball.motion.velocity = Eigen::Vector3d(-0.1, 0.0, 0.0);
  ASSERT_TRUE(validateObstacle(ball).empty());
  const std::vector<Obstacle> obs = {ball};
  Tracker tr(model, opt);
  Eigen::VectorXd q(6);
  q << 0.1, 0.0, 0.1, 0.0, 0.1, 0.0;
  tr.reset(q);
  const Eigen::Vector3d target = tipOf(model, q);
  for (int i = 1; i <= 400; ++i) {
    const double t = 0.01 * i;
    const Eigen::VectorXd qp = tr.configuration();
    const StepResult r = tr.step(target, obs, t);
    ASSERT_NE(r.status, TrackStatus::HOLD) << "step " << i << ": " << r.message;
    expectStepFeasible(model, opt, qp, r, obs, t);
  }
}

TEST_F(TrackerTest, RegionModeKeepsStillWhenNothingPushes) {
  Tracker tr(model, opt);
  Eigen::VectorXd q(6);
  q << 0.3, 0.5, 0.3, 0.5, 0.3, 0.5;
  tr.reset(q);
  Region region;
  region.center = tipOf(model, q);
  region.size = Eigen::Vector3d(0.1, 0.1, 0.1);
  const StepResult r = tr.stepRegion(region, none, 0.0);
  EXPECT_EQ(r.status, TrackStatus::TRACKING);
  EXPECT_EQ(r.error, 0.0);
  EXPECT_LT((toUV(r.q) - toUV(q)).norm(), 1e-7);
}

TEST_F(TrackerTest, RegionModeBringsTipIntoRegion) {
  Tracker tr(model, opt);
  Eigen::VectorXd q(6);
  q << 0.3, 0.0, 0.3, 0.0, 0.3, 0.0;
  tr.reset(q);
  Region region;
  region.center = tipOf(model, q) + Eigen::Vector3d(0.05, 0.03, -0.02);
  region.size = Eigen::Vector3d(0.02, 0.02, 0.02);
  StepResult r;
  for (int i = 0; i < 100; ++i) r = tr.stepRegion(region, none, 0.0);
  EXPECT_LT(r.error, 1e-5);
  EXPECT_EQ(r.status, TrackStatus::TRACKING);
}

TEST_F(TrackerTest, TendonStrokeLimitIsRespected) {
  opt.tendon_stroke = 0.01;
  Tracker tr(model, opt);
  TendonMap tm(model);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6), dl(12);
  tr.reset(q);
  StepResult r;
  for (int i = 0; i < 200; ++i) {
    r = tr.step(Eigen::Vector3d(0.25, 0.1, 0.25), none, 0.01 * i);  // needs large bends
    tm.jointToActuator(r.q, dl);
    ASSERT_LE(dl.cwiseAbs().maxCoeff(), 0.01 + 1e-9);
  }
  EXPECT_NE(r.status, TrackStatus::TRACKING);
}

TEST_F(TrackerTest, FiniteDifferenceGradientsReachTheSameSolution) {
  TrackerOptions fd = opt;
  fd.finite_difference_gradients = true;
  const std::vector<Obstacle> obs = {sphere("ball", Eigen::Vector3d(0.2, 0.0, 0.3), 0.04)};
  Tracker a(model, opt), b(model, fd);
  Eigen::VectorXd q(6);
  q << 0.2, 0.3, 0.2, 0.0, 0.2, 0.0;
  a.reset(q);
  b.reset(q);
  StepResult ra, rb;
  for (int i = 0; i < 200; ++i) {
    ra = a.step(Eigen::Vector3d(0.1, 0.1, 0.35), obs, 0.0);
    rb = b.step(Eigen::Vector3d(0.1, 0.1, 0.35), obs, 0.0);
  }
  EXPECT_LT((ra.tip - rb.tip).norm(), 1e-4);
  EXPECT_EQ(ra.status, rb.status);
  EXPECT_GT(rb.evaluations, 0);
}

TEST(TrackerOptionsTest, InvalidOptionsAndResetAreRejected) {
  const RobotModel model = test::prototype();
  for (int field = 0; field < 6; ++field) {
    TrackerOptions o;
    switch (field) {
      case 0: o.dt = 0; break;
      case 1: o.safety_margin = -1; break;
      case 2: o.max_step = std::nan(""); break;
      case 3: o.max_tip_speed = -0.1; break;
      case 4: o.max_evaluations = 0; break;
      case 5: o.max_time = 0; break;
    }
    EXPECT_THROW(Tracker(model, o), std::invalid_argument) << field;
  }
  Tracker tr(model, TrackerOptions());
  EXPECT_THROW(tr.reset(Eigen::VectorXd::Zero(4)), std::invalid_argument);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[3] = std::nan("");
  EXPECT_THROW(tr.reset(q), std::invalid_argument);
  q.setZero();
  q[0] = 2.5;
  EXPECT_THROW(tr.reset(q), std::invalid_argument);
  EXPECT_THROW(tr.setSolver(nullptr), std::invalid_argument);
  EXPECT_STREQ(trackStatusName(TrackStatus::BLOCKED), "BLOCKED");
}
