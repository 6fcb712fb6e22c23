// The tracker's post-check and grown margins (session 2): a ball pushing into the body is kept at the grown margin
// (safety margin + |v| dt) without falling into RECOVERING, and with no candidate pairs at all (candidate_cutoff 0)
// the post-check alone (displacement bounds, exact queries, re-solves) still keeps every step clear.
#include <gtest/gtest.h>

#include "continuum_avoidance/core/scenario_runner.h"
#include "continuum_avoidance/core/tracker.h"
#include "exact_checker.h"
#include "test_util.h"

using namespace continuum_avoidance;

TEST(TrackerPostCheck, PushingBallIsKeptAtTheGrownMargin) {
  const RobotModel model = test::prototype();
  TrackerOptions opt;
  opt.max_time = 1.0;  // the evaluation cap bounds each step: a loaded machine must not change the run
  Obstacle ball;
  ball.name = "ball";
  ConvexPart p;
  p.type = ShapeType::Sphere;
  p.radius = 0.04;
  p.bounding_radius = 0.04;
  ball.parts.push_back(p);
  ball.pose.p = Eigen::Vector3d(0.25, 0.0, 0.25);
  ball.motion.type = MotionModel::Type::Linear;
  ball.motion.velocity = Eigen::Vector3d(-0.1, 0.0, 0.0);
  ASSERT_TRUE(validateObstacle(ball).empty());
  const std::vector<Obstacle> obs = {ball};
  const double grown = opt.safety_margin + 0.1 * opt.dt;
  Tracker tr(model, opt);
  Eigen::VectorXd q(6);
  q << 0.1, 0.0, 0.1, 0.0, 0.1, 0.0;
  tr.reset(q);
  KinematicsData kd(model);
  forwardKinematics(model, kd, q, false);
  const Eigen::Vector3d target = kd.tip().p;
  int pushed = 0;
  for (int i = 1; i <= 400; ++i) {
    const double t = 0.01 * i;
    const StepResult r = tr.step(target, obs, t);
    ASSERT_NE(r.status, TrackStatus::HOLD) << "step " << i << ": " << r.message;
    EXPECT_NE(r.status, TrackStatus::RECOVERING) << "step " << i << ": " << r.message;
    // The body's own cover keeps the grown margin, so the ball's motion over the next period leaves the safety
    // margin; the exact tube (inside the cover) is at least as far.
    EXPECT_GE(r.min_clearance, grown - 1e-6) << "step " << i;
    EXPECT_GE(test::exactMinClearance(model, r.q, obs, t), grown - 1e-6) << "step " << i;
    EXPECT_GE(test::exactMinClearance(model, r.q, obs, t + opt.dt), opt.safety_margin) << "step " << i;
    if (r.status == TrackStatus::BLOCKED) ++pushed;
  }
  EXPECT_GT(pushed, 50);  // the ball did push the body off its target
}

TEST(TrackerPostCheck, WithoutCandidatePairsThePostCheckStillKeepsEveryStepClear) {
  Scenario sc = loadScenarioFile(std::string(CA_PACKAGE_DIR) + "/config/scenarios/sim2a_multiple_obstacles.yaml");
  TrackerOptions o = sc.tracker;
  o.max_time = 1.0;
  o.candidate_cutoff = 0.0;  // only pairs already inside their margin start as NLP constraints
  o.max_resolves = 4;
  const std::vector<RunRow> rows = runScenario(sc, &o);
  int violations = 0, held = 0, resolved_pairs = 0;
  for (const RunRow& r : rows) {
    const double c = test::exactMinClearance(*sc.robot, r.result.q, sc.scene.obstacles, r.t);
    if (c < o.safety_margin) ++violations;
    EXPECT_LE(r.result.min_clearance, c + 1e-6) << "step " << r.step;
    if (r.result.status == TrackStatus::HOLD) ++held;
    resolved_pairs += r.result.clearance_constraints;
  }
  EXPECT_EQ(violations, 0);
  EXPECT_GT(resolved_pairs, 0);  // the post-check did find left-out pairs and added them
  RecordProperty("hold_steps", held);
}
