// Message <-> core conversions: round trips, and rejection (never clamping) of bad values, naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "continuum_avoidance/core/obstacle.h"
#include "continuum_avoidance/ros/conversions.h"
#include "test_util.h"

namespace continuum_avoidance {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

SceneObstacle sphereMsg(const std::string& name, double r) {
  SceneObstacle o;
  o.name = name;
  o.type = SceneObstacle::SPHERE;
  o.dimensions = {r};
  o.pose.position.x = 0.2;
  o.pose.orientation.w = 1.0;
  return o;
}

bool anyContains(const std::vector<std::string>& v, const std::string& s) {
  for (const auto& x : v)
    if (x.find(s) != std::string::npos) return true;
  return false;
}

TEST(Conversions, ConfigurationRoundTrip) {
  const RobotModel m = test::prototype();
  std::mt19937 rng(3);
  for (int i = 0; i < 200; ++i) {
    const Eigen::VectorXd q = test::randomConfiguration(m, rng);
    Configuration msg;
    configurationToMsg(q, msg);
    Eigen::VectorXd back;
    std::string why;
    ASSERT_TRUE(configurationFromMsg(m, msg, back, why)) << why;
    EXPECT_TRUE(test::expectNear(q, back, 0.0));
  }
}

TEST(Conversions, BadConfigurationsAreRejected) {
  const RobotModel m = test::prototype();
  Configuration msg;
  configurationToMsg(Eigen::VectorXd::Constant(6, 0.3), msg);
  Eigen::VectorXd q;
  std::string why;
  Configuration c = msg;
  c.theta.pop_back();
  EXPECT_FALSE(configurationFromMsg(m, c, q, why));
  EXPECT_NE(why.find("need 3 values"), std::string::npos) << why;
  c = msg;
  c.phi[1] = kNaN;
  EXPECT_FALSE(configurationFromMsg(m, c, q, why));
  EXPECT_NE(why.find("segment 2"), std::string::npos) << why;
  c = msg;
  c.theta[2] = m.segment(2).theta_max + 1e-6;
  EXPECT_FALSE(configurationFromMsg(m, c, q, why));
  EXPECT_NE(why.find("theta_3"), std::string::npos) << why;
  c = msg;
  c.theta[0] = -1e-3;
  EXPECT_FALSE(configurationFromMsg(m, c, q, why));
  // Round-off within kThetaTolerance is accepted and clamped into the limits.
  c = msg;
  c.theta[0] = -0.5 * kThetaTolerance;
  ASSERT_TRUE(configurationFromMsg(m, c, q, why)) << why;
  EXPECT_EQ(q[0], 0.0);
}

TEST(Conversions, PoseRejectsZeroAndNonUnitQuaternions) {
  geometry_msgs::Pose p;
  Frame f;
  std::string why;
  EXPECT_FALSE(fromPose(p, f, why));  // all-zero quaternion
  EXPECT_NE(why.find("orientation"), std::string::npos);
  p.orientation.w = 1.0;
  p.position.z = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(fromPose(p, f, why));
  EXPECT_NE(why.find("position"), std::string::npos);
  p.position.z = 0.1;
  p.orientation.w = 0.9995;  // within 1e-3 of unit: renormalised
  ASSERT_TRUE(fromPose(p, f, why)) << why;
  EXPECT_NEAR((f.R * f.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
}

TEST(Conversions, ObstacleRoundTripEveryShape) {
  std::vector<SceneObstacle> msgs;
  msgs.push_back(sphereMsg("s", 0.05));
  SceneObstacle b = sphereMsg("b", 0);
  b.type = SceneObstacle::BOX;
  b.dimensions = {0.1, 0.2, 0.3};
  b.pose.orientation.w = std::cos(0.3);
  b.pose.orientation.z = std::sin(0.3);
  b.twist.linear.y = -0.05;
  msgs.push_back(b);
  SceneObstacle c = sphereMsg("c", 0);
  c.type = SceneObstacle::CYLINDER;
  c.dimensions = {0.3, 0.1};
  msgs.push_back(c);
  SceneObstacle k = c;
  k.name = "k";
  k.type = SceneObstacle::CAPSULE;
  msgs.push_back(k);
  SceneObstacle v = sphereMsg("v", 0);
  v.type = SceneObstacle::CONVEX;
  v.dimensions.clear();
  for (auto [x, y, z] : std::vector<std::array<double, 3>>{{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0, 0, 0.1}}) {
    geometry_msgs::Point p;
    p.x = x, p.y = y, p.z = z;
    v.vertices.push_back(p);
  }
  msgs.push_back(v);
  SceneObstacle w = sphereMsg("window", 0);
  w.type = SceneObstacle::COMPOSITE;
  w.dimensions.clear();
  for (int i = 0; i < 2; ++i) {
    ObstaclePart part;
    part.type = ObstaclePart::BOX;
    part.dimensions = {0.48, 0.05, 0.04};
    part.pose.position.y = i ? -0.135 : 0.135;
    part.pose.orientation.w = 1.0;
    w.parts.push_back(part);
  }
  msgs.push_back(w);
  ObstacleArray arr;
  arr.obstacles = msgs;
  std::vector<Obstacle> core;
  std::vector<std::string> problems;
  ASSERT_TRUE(obstaclesFromMsg(arr, core, problems)) << joinProblems(problems, 20);
  ASSERT_EQ(core.size(), msgs.size());
  EXPECT_EQ(core[1].motion.type, MotionModel::Type::Linear);
  EXPECT_TRUE(core[5].composite);
  EXPECT_EQ(core[5].parts.size(), 2u);
  for (size_t i = 0; i < core.size(); ++i) {
    SceneObstacle back;
    obstacleToMsg(core[i], 0.0, back);
    EXPECT_EQ(back.name, msgs[i].name);
    EXPECT_EQ(back.type, msgs[i].type) << msgs[i].name;
    EXPECT_EQ(back.dimensions, msgs[i].dimensions) << msgs[i].name;
    EXPECT_EQ(back.vertices.size(), msgs[i].vertices.size());
    EXPECT_EQ(back.parts.size(), msgs[i].parts.size());
    EXPECT_NEAR(back.pose.position.x, msgs[i].pose.position.x, 1e-12);
    EXPECT_NEAR(std::abs(back.pose.orientation.w), std::abs(msgs[i].pose.orientation.w), 1e-12);
    EXPECT_NEAR(back.twist.linear.y, msgs[i].twist.linear.y, 1e-12);
  }
  // The motion advances the pose: linear velocity -0.05 m/s for 2 s.
  SceneObstacle moved;
  obstacleToMsg(core[1], 2.0, moved);
  EXPECT_NEAR(moved.pose.position.y, -0.1, 1e-12);
  // The bounding radius contains the part.
  EXPECT_NEAR(core[1].parts[0].bounding_radius, 0.5 * std::sqrt(0.01 + 0.04 + 0.09), 1e-12);
}

TEST(Conversions, MalformedObstaclesAreRejectedNamingTheField) {
  auto reject = [](std::vector<SceneObstacle> msgs, const std::string& expect) {
    ObstacleArray arr;
    arr.obstacles = msgs;
    std::vector<Obstacle> core;
    std::vector<std::string> problems;
    EXPECT_FALSE(obstaclesFromMsg(arr, core, problems)) << expect;
    EXPECT_TRUE(core.empty()) << "a rejected array must yield no obstacles";
    EXPECT_TRUE(anyContains(problems, expect)) << expect << " not in: " << joinProblems(problems, 20);
  };
  SceneObstacle s = sphereMsg("ball", 0.05);
  SceneObstacle bad = s;
  bad.dimensions = {-0.05};
  reject({bad}, "ball.");
  bad = s;
  bad.dimensions = {kNaN};
  reject({bad}, "ball.");
  bad = s;
  bad.dimensions = {0.05, 0.1};
  reject({bad}, "ball.dimensions: needs 1 values");
  bad = s;
  bad.type = 17;
  reject({bad}, "ball.type: unknown shape type 17");
  bad = s;
  bad.pose.orientation.w = 0.0;
  reject({bad}, "ball.pose.orientation");
  bad = s;
  bad.twist.linear.x = kNaN;
  reject({bad}, "ball.twist.linear");
  bad = s;
  bad.name = "";
  reject({bad}, "name: must not be empty");
  reject({s, s}, "ball.name: duplicate obstacle name");
  SceneObstacle flat = sphereMsg("flat", 0);
  flat.type = SceneObstacle::CONVEX;
  flat.dimensions.clear();
  for (int i = 0; i < 5; ++i) {  // coplanar vertices
    geometry_msgs::Point p;
    p.x = std::cos(i), p.y = std::sin(i), p.z = 0.0;
    flat.vertices.push_back(p);
  }
  reject({flat}, "flat.");
  SceneObstacle comp = sphereMsg("comp", 0);
  comp.type = SceneObstacle::COMPOSITE;
  comp.dimensions.clear();
  reject({comp}, "comp.parts: a composite obstacle needs at least one part");
  // One bad obstacle rejects the whole array, even with good ones around it.
  reject({sphereMsg("good", 0.05), bad, sphereMsg("good2", 0.05)}, "name: must not be empty");
  // An empty array is a valid empty scene.
  ObstacleArray empty;
  std::vector<Obstacle> core;
  std::vector<std::string> problems;
  EXPECT_TRUE(obstaclesFromMsg(empty, core, problems));
}

TEST(Conversions, StatusCodesMatchTheCoreEnum) {
  for (int s = 0; s <= static_cast<int>(TrackStatus::INVALID_INPUT); ++s) {
    StepResult r;
    r.status = static_cast<TrackStatus>(s);
    TrackingStatus msg;
    stepResultToMsg(r, msg);
    EXPECT_EQ(msg.status, s);
    EXPECT_EQ(msg.status_name, trackStatusName(r.status));
  }
  EXPECT_EQ(std::string(trackStatusName(TrackStatus::HOLD)), "HOLD");
  EXPECT_EQ(TrackingStatus::HOLD, 5);
}

}  // namespace
}  // namespace continuum_avoidance
