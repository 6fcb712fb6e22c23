// Obstacles: scene parsing (every shape and motion), per-obstacle rejection naming the obstacle and the field,
// motion models against closed forms and finite differences, bounding radii.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/core/obstacle.h"
#include "continuum_avoidance/core/yaml_util.h"
#include "test_util.h"

using namespace continuum_avoidance;

namespace {
Scene sceneFrom(const std::string& text) { return parseScene(yaml_util::loadString(text, "test.yaml"), "test.yaml"); }

bool anyContains(const std::vector<std::string>& v, const std::string& needle) {
  for (const auto& s : v)
    if (s.find(needle) != std::string::npos) return true;
  return false;
}
std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}
}  // namespace

TEST(Scene, ExampleSceneLoadsEveryShapeAndMotion) {
  const Scene s = loadSceneFile(std::string(CA_PACKAGE_DIR) + "/config/scenes/example_scene.yaml");
  EXPECT_TRUE(s.rejected.empty()) << joined(s.rejected);
  ASSERT_EQ(s.obstacles.size(), 6u);
  std::set<ShapeType> shapes;
  std::set<MotionModel::Type> motions;
  bool composite = false;
  for (const auto& o : s.obstacles) {
    EXPECT_TRUE(validateObstacle(o).empty()) << o.name << ": " << joined(validateObstacle(o));
    for (const auto& p : o.parts) shapes.insert(p.type);
    motions.insert(o.motion.type);
    composite = composite || o.composite;
  }
  EXPECT_EQ(shapes.size(), 5u);
  EXPECT_EQ(motions.size(), 4u);
  EXPECT_TRUE(composite);
  const Obstacle& window = s.obstacles[5];
  EXPECT_EQ(window.name, "window");
  EXPECT_EQ(window.parts.size(), 4u);
  EXPECT_NEAR(window.parts[0].pose.p.z(), 0.09, 1e-15);
  // The quaternion [0, sin(pi/4), 0, cos(pi/4)] turns the capsule's local z onto world x.
  EXPECT_TRUE(test::expectNear(s.obstacles[3].pose.R * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), 1e-12));
  // Waypoint obstacle without 'position' starts at its first waypoint.
  EXPECT_TRUE(test::expectNear(s.obstacles[4].poseAt(0.0).p, Eigen::Vector3d(-0.2, -0.2, 0.5), 0));
}

TEST(Scene, ParsedValuesAndUnits) {
  const Scene s = sceneFrom(R"(
obstacles:
  - {name: a, type: sphere, radius: 0.07, position: [0.26, 0.2, 0.2]}
  - {name: b, type: box, size: [0.1, 0.2, 0.3], position: [0, 0, 1], rpy: [0, 0, 1.5707963267948966]}
  - {name: c, type: cylinder, radius: 0.05, height: 0.3, position: [1, 0, 0]}
  - {name: d, type: capsule, radius: 0.02, height: 0.1, position: [1, 1, 0]}
  - {name: e, type: convex, vertices: [[0,0,0],[1,0,0],[0,1,0],[0,0,1]], position: [0, 0, 0]}
)");
  ASSERT_TRUE(s.rejected.empty()) << joined(s.rejected);
  ASSERT_EQ(s.obstacles.size(), 5u);
  EXPECT_EQ(s.obstacles[0].parts[0].radius, 0.07);
  EXPECT_NEAR(s.obstacles[0].boundingRadius(), 0.07, 1e-15);
  EXPECT_TRUE(test::expectNear(s.obstacles[1].parts[0].size, Eigen::Vector3d(0.1, 0.2, 0.3), 0));
  EXPECT_TRUE(test::expectNear(s.obstacles[1].pose.R * Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_NEAR(s.obstacles[1].boundingRadius(), 0.5 * std::sqrt(0.01 + 0.04 + 0.09), 1e-15);
  EXPECT_NEAR(s.obstacles[2].boundingRadius(), std::hypot(0.05, 0.15), 1e-15);
  EXPECT_NEAR(s.obstacles[3].boundingRadius(), 0.07, 1e-15);
  EXPECT_NEAR(s.obstacles[4].boundingRadius(), 1.0, 1e-15);
  EXPECT_FALSE(s.obstacles[4].composite);
}

TEST(Scene, InvalidObstaclesAreRejectedByNameAndFieldTheRestLoads) {
  struct Case {
    std::string yaml, needle;
  };
  const std::vector<Case> cases = {
      {"{name: neg, type: sphere, radius: -0.1, position: [0,0,0]}", "neg.radius: must be a finite number > 0"},
      {"{name: zero, type: box, size: [0.1, 0, 0.1], position: [0,0,0]}", "zero.size[1]: must be a finite number > 0"},
      {"{name: nan, type: sphere, radius: .nan, position: [0,0,0]}", "nan.radius: must be finite"},
      {"{name: infpos, type: sphere, radius: 0.1, position: [0, .inf, 0]}", "infpos.position[1]: must be finite"},
      {"{name: cyl, type: cylinder, radius: 0.1, height: 0, position: [0,0,0]}", "cyl.height: must be a finite number > 0"},
      {"{name: cap, type: capsule, radius: 0.1, position: [0,0,0]}", "cap.height: missing"},
      {"{name: few, type: convex, vertices: [[0,0,0],[1,0,0],[0,1,0]], position: [0,0,0]}",
       "few.vertices: needs at least 4 non-coplanar vertices (got 3)"},
      {"{name: flat, type: convex, vertices: [[0,0,0],[1,0,0],[0,1,0],[1,1,0],[0.5,0.5,0]], position: [0,0,0]}",
       "flat.vertices: are coplanar"},
      {"{name: badv, type: convex, vertices: [[0,0,0],[1,0],[0,1,0],[0,0,1]], position: [0,0,0]}",
       "badv.vertices[1]: must have 3 elements"},
      {"{name: what, type: pyramid, position: [0,0,0]}", "what.type: unknown obstacle type 'pyramid'"},
      {"{name: nopos, type: sphere, radius: 0.1}", "nopos.position: missing"},
      {"{name: extra, type: sphere, radius: 0.1, size: [1,1,1], position: [0,0,0]}",
       "extra.size: not used by type 'sphere'"},
      {"{name: typo, type: sphere, radus: 0.1, position: [0,0,0]}", "typo.radus: unknown key"},
      {"{name: quat, type: sphere, radius: 0.1, position: [0,0,0], quaternion: [0, 0, 0, 0]}",
       "quat.quaternion: must be a unit quaternion"},
      {"{name: both, type: sphere, radius: 0.1, position: [0,0,0], rpy: [0,0,0], quaternion: [0,0,0,1]}",
       "both: give either 'rpy' or 'quaternion'"},
      {"{type: sphere, radius: 0.1, position: [0,0,0]}", "obstacles[1].name: missing"},
      {"{name: mv, type: sphere, radius: 0.1, position: [0,0,0], motion: {type: teleport}}",
       "mv.motion.type: unknown motion type 'teleport'"},
      {"{name: osc, type: sphere, radius: 0.1, position: [0,0,0], motion: {type: oscillate, amplitude: [1,0,0], "
       "frequency: 0}}",
       "osc.motion.frequency: must be a finite number > 0 Hz"},
      {"{name: wp, type: sphere, radius: 0.1, motion: {type: waypoints, times: [0, 2, 1], positions: [[0,0,0],[1,0,0],[2,0,0]]}}",
       "wp.motion.times[2]: must be strictly increasing"},
      {"{name: wp2, type: sphere, radius: 0.1, motion: {type: waypoints, times: [0, 1], positions: [[0,0,0]]}}",
       "wp2.motion.positions: needs one position per time"},
      {"{name: lin, type: sphere, radius: 0.1, position: [0,0,0], motion: {type: linear, velocity: [0, .nan, 0]}}",
       "lin.motion.velocity[1]: must be finite"},
      {"{name: comp, type: composite, position: [0,0,0], parts: []}", "comp.parts: must be a non-empty list"},
      {"{name: comp2, type: composite, position: [0,0,0], parts: [{type: box, size: [1,1,-1], position: [0,0,0]}]}",
       "comp2.parts[0].size[2]: must be a finite number > 0"},
      {"{name: nest, type: composite, position: [0,0,0], parts: [{type: composite, position: [0,0,0]}]}",
       "nest.parts[0].type: unknown part type 'composite'"},
      {"{name: ppos, type: composite, position: [0,0,0], parts: [{type: sphere, radius: 0.1}]}",
       "ppos.parts[0].position: missing"},
  };
  for (const auto& c : cases) {
    const std::string text = "obstacles:\n  - {name: good, type: sphere, radius: 0.1, position: [0, 0, 0]}\n  - " +
                             c.yaml + "\n  - {name: good2, type: box, size: [1, 1, 1], position: [1, 0, 0]}\n";
    const Scene s = sceneFrom(text);
    ASSERT_EQ(s.obstacles.size(), 2u) << c.yaml << "\n" << joined(s.rejected);
    EXPECT_EQ(s.obstacles[0].name, "good");
    EXPECT_EQ(s.obstacles[1].name, "good2");
    ASSERT_EQ(s.rejected.size(), 1u) << c.yaml;
    EXPECT_NE(s.rejected[0].find(c.needle), std::string::npos) << c.yaml << "\n got: " << s.rejected[0];
  }
}

TEST(Scene, DuplicateNamesRejectTheSecond) {
  const Scene s = sceneFrom(R"(
obstacles:
  - {name: a, type: sphere, radius: 0.1, position: [0, 0, 0]}
  - {name: a, type: sphere, radius: 0.2, position: [1, 0, 0]}
)");
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].parts[0].radius, 0.1);
  ASSERT_EQ(s.rejected.size(), 1u);
  EXPECT_TRUE(anyContains(s.rejected, "a.name: duplicate obstacle name"));
}

TEST(Scene, EmptyListIsValidMissingListThrows) {
  EXPECT_TRUE(sceneFrom("obstacles: []\n").obstacles.empty());
  EXPECT_THROW(sceneFrom("things: []\n"), ConfigError);
  EXPECT_THROW(sceneFrom("obstacles: {a: 1}\n"), ConfigError);
  try {
    loadSceneFile("/nonexistent/scene.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.yaml"), std::string::npos);
  }
}

TEST(Scene, ThousandsOfObstaclesLoad) {
  std::string text = "obstacles:\n";
  for (int i = 0; i < 3000; ++i)
    text += "  - {name: o" + std::to_string(i) + ", type: sphere, radius: 0.01, position: [" + std::to_string(i) +
            ", 0, 0]}\n";
  const Scene s = sceneFrom(text);
  EXPECT_EQ(s.obstacles.size(), 3000u);
  EXPECT_TRUE(s.rejected.empty());
}

TEST(Obstacle, ValidateProgrammaticObstacles) {
  EXPECT_TRUE(validateObstacle(makeObstacle("s", {spherePart(0.1)}, Frame())).empty());
  auto bad = makeObstacle("b", {boxPart(Eigen::Vector3d(0.1, -1, 0.1))}, Frame());
  EXPECT_TRUE(anyContains(validateObstacle(bad), "b.size[1]"));
  auto nanpose = makeObstacle("p", {spherePart(0.1)}, Frame());
  nanpose.pose.p.x() = std::nan("");
  EXPECT_TRUE(anyContains(validateObstacle(nanpose), "p.position: must be finite"));
  auto notrot = makeObstacle("r", {spherePart(0.1)}, Frame());
  notrot.pose.R(0, 0) = 2.0;
  EXPECT_TRUE(anyContains(validateObstacle(notrot), "r.orientation"));
  auto small = makeObstacle("br", {boxPart(Eigen::Vector3d(1, 1, 1))}, Frame());
  small.parts[0].bounding_radius = 0.1;
  EXPECT_TRUE(anyContains(validateObstacle(small), "br.bounding_radius"));
  auto mixed = makeObstacle("m", {spherePart(0.1)}, Frame());
  mixed.parts[0].height = 1.0;
  EXPECT_TRUE(anyContains(validateObstacle(mixed), "m.height: not used by type 'sphere'"));
  EXPECT_TRUE(anyContains(validateObstacle(makeObstacle("", {spherePart(0.1)}, Frame())), "name"));
  EXPECT_TRUE(anyContains(validateObstacle(makeObstacle("e", {}, Frame())), "e.parts"));
}

TEST(Motion, ClosedFormsAndVelocityIsTheDerivative) {
  const Eigen::Vector3d p0(0.1, 0.2, 0.3);
  MotionModel lin;
  lin.type = MotionModel::Type::Linear;
  lin.velocity = Eigen::Vector3d(0.0, -0.05, 0.01);
  MotionModel osc;
  osc.type = MotionModel::Type::Oscillate;
  osc.amplitude = Eigen::Vector3d(0.04, 0.0, -0.02);
  osc.frequency = 0.3;
  osc.phase = 0.5;
  MotionModel wp;
  wp.type = MotionModel::Type::Waypoints;
  wp.times = {1.0, 3.0, 4.0};
  wp.positions = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.2, 0, 0), Eigen::Vector3d(0.2, 0.1, 0)};
  EXPECT_TRUE(test::expectNear(lin.positionAt(p0, 2.0), p0 + 2.0 * lin.velocity, 1e-15));
  EXPECT_TRUE(test::expectNear(osc.positionAt(p0, 1.7), p0 + osc.amplitude * std::sin(2 * M_PI * 0.3 * 1.7 + 0.5), 1e-15));
  EXPECT_TRUE(test::expectNear(wp.positionAt(p0, 0.0), wp.positions[0], 0));     // before the first: holds it
  EXPECT_TRUE(test::expectNear(wp.positionAt(p0, 2.0), Eigen::Vector3d(0.1, 0, 0), 1e-15));
  EXPECT_TRUE(test::expectNear(wp.positionAt(p0, 3.5), Eigen::Vector3d(0.2, 0.05, 0), 1e-15));
  EXPECT_TRUE(test::expectNear(wp.positionAt(p0, 10.0), wp.positions[2], 0));    // holds the last
  EXPECT_TRUE(test::expectNear(wp.velocityAt(10.0), Eigen::Vector3d::Zero(), 0));
  EXPECT_NEAR(lin.maxSpeed(), lin.velocity.norm(), 1e-15);
  EXPECT_NEAR(wp.maxSpeed(), 0.1, 1e-15);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0.0, 5.0);
  for (const MotionModel* m : {&lin, &osc, &wp}) {
    for (int i = 0; i < 200; ++i) {
      const double t = U(rng), h = 1e-6;
      if (m == &wp && (std::abs(t - 1) < 2 * h || std::abs(t - 3) < 2 * h || std::abs(t - 4) < 2 * h)) continue;
      const Eigen::Vector3d fd = (m->positionAt(p0, t + h) - m->positionAt(p0, t - h)) / (2 * h);
      EXPECT_TRUE(test::expectNear(m->velocityAt(t), fd, 1e-8)) << t;
      EXPECT_LE(m->velocityAt(t).norm(), m->maxSpeed() + 1e-12);
    }
  }
  Obstacle o = makeObstacle("o", {spherePart(0.1)}, Frame{Eigen::Matrix3d::Identity(), p0}, osc);
  EXPECT_TRUE(test::expectNear(o.poseAt(1.7).p, osc.positionAt(p0, 1.7), 0));
  EXPECT_TRUE(test::expectNear(o.velocityAt(1.7), osc.velocityAt(1.7), 0));
}

TEST(Obstacle, BoundingRadiusContainsEveryPart) {
  const Scene s = loadSceneFile(std::string(CA_PACKAGE_DIR) + "/config/scenes/example_scene.yaml");
  // Sample points on each part's surface and check they are inside the bounding sphere about the obstacle origin.
  std::mt19937 rng(5);
  std::normal_distribution<double> N(0.0, 1.0);
  for (const auto& o : s.obstacles) {
    const double R = o.boundingRadius();
    for (const auto& p : o.parts) {
      for (int i = 0; i < 500; ++i) {
        Eigen::Vector3d d(N(rng), N(rng), N(rng));
        d.normalize();
        Eigen::Vector3d x = Eigen::Vector3d::Zero();  // the part's support point in direction d
        switch (p.type) {
          case ShapeType::Sphere: x = p.radius * d; break;
          case ShapeType::Box: x = 0.5 * p.size.cwiseProduct(d.cwiseSign()); break;
          case ShapeType::Capsule: x = Eigen::Vector3d(0, 0, 0.5 * p.height * (d.z() > 0 ? 1 : -1)) + p.radius * d; break;
          case ShapeType::Cylinder: {
            Eigen::Vector2d xy(d.x(), d.y());
            xy = xy.norm() > 0 ? Eigen::Vector2d(p.radius * xy.normalized()) : Eigen::Vector2d::Zero();
            x = Eigen::Vector3d(xy.x(), xy.y(), 0.5 * p.height * (d.z() > 0 ? 1 : -1));
            break;
          }
          case ShapeType::Convex: {
            x = p.vertices[0];
            for (const auto& v : p.vertices)
              if (v.dot(d) > x.dot(d)) x = v;
            break;
          }
        }
        EXPECT_LE((p.pose * x).norm(), R + 1e-12) << o.name;
      }
    }
  }
}
