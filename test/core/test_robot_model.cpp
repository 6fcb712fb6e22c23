// RobotModel YAML loading: the shipped file loads; every malformed case gives an error naming file, key, problem.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/core/robot_model.h"
#include "test_util.h"

using namespace continuum_avoidance;

namespace {

const char* kGood = R"(
base: {position: [0, 0, 0], rpy: [0, 0, 0]}
segments:
  - {length: 0.15, disk_radius: 0.032, disk_count: 6, tendon_hole_radius: 0.027, tendon_angles_deg: [0, 90, 180, 270], theta_max: 2.0}
  - {length: 0.15, disk_radius: 0.032, disk_count: 6, tendon_hole_radius: 0.027, tendon_angles_deg: [30, 120, 210, 300], theta_max: 2.0}
)";

/// Replaces the first occurrence of `from` in the good file by `to`.
std::string mutate(const std::string& from, const std::string& to) {
  std::string s = kGood;
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

/// Expects loading `text` to fail with a message containing every string in `needles`.
void expectError(const std::string& text, const std::vector<std::string>& needles) {
  try {
    RobotModel::fromYamlString(text, "bad_robot.yaml");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(e.source(), "bad_robot.yaml");
    EXPECT_NE(msg.find("bad_robot.yaml"), std::string::npos) << msg;
    for (const auto& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in:\n" << msg;
  }
}

}  // namespace

TEST(RobotModelYaml, ShippedPrototypeLoads) {
  const RobotModel m = test::prototype();
  EXPECT_EQ(m.numSegments(), 3);
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(m.segment(k).length, 0.15);
    EXPECT_DOUBLE_EQ(m.segment(k).disk_radius, 0.032);
    EXPECT_EQ(m.segment(k).disk_count, 6);
    EXPECT_DOUBLE_EQ(m.segment(k).tendon_hole_radius, 0.027);
    EXPECT_DOUBLE_EQ(m.segment(k).theta_max, 2.0);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(m.segment(k).tendon_angles[i], (30.0 * k + 90.0 * i) * M_PI / 180, 1e-15);
  }
  EXPECT_EQ(m.numDisks(), 18);
  EXPECT_EQ(m.numTendons(), 12);
  EXPECT_EQ(m.tendonSegment(11), 2);
  EXPECT_EQ(m.firstTendon(2), 8);
}

TEST(RobotModelYaml, GoodStringLoadsWithBasePose) {
  const std::string s = mutate("base: {position: [0, 0, 0], rpy: [0, 0, 0]}",
                               "base: {position: [1, 2, 3], quaternion: [0, 0, 0.7071067811865476, 0.7071067811865476]}");
  const RobotModel m = RobotModel::fromYamlString(s);
  EXPECT_NEAR(m.base().p.y(), 2.0, 1e-15);
  EXPECT_NEAR(m.base().R(1, 0), 1.0, 1e-12);  // 90 deg about z
}

TEST(RobotModelYaml, MissingFile) {
  try {
    RobotModel::fromYamlFile("/nonexistent/robot.yaml");
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.yaml: cannot open file"), std::string::npos) << e.what();
  }
}

TEST(RobotModelYaml, FileErrorsNameTheFile) {
  const std::string path = ::testing::TempDir() + "/bad_length_robot.yaml";
  std::ofstream(path) << mutate("length: 0.15", "length: -0.15");
  try {
    RobotModel::fromYamlFile(path);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path + ": segments[0].length: must be > 0 m"), std::string::npos) << msg;
  }
  std::remove(path.c_str());
}

TEST(RobotModelYaml, EveryMalformedCaseIsNamed) {
  expectError("", {"empty"});
  expectError("segments: [", {"YAML syntax error"});
  expectError("- 1\n- 2\n", {"top level must be a map"});
  expectError("base: {position: [0, 0, 0]}\n", {"segments: missing"});
  expectError("segments: 3\n", {"segments: must be a list"});
  expectError("segments: []\n", {"segments: must list at least one segment"});
  expectError("segments: [5]\n", {"segments[0]: must be a map"});
  expectError(mutate("length: 0.15, ", ""), {"segments[0].length: missing"});
  expectError(mutate("length: 0.15", "length: -0.15"), {"segments[0].length: must be > 0 m"});
  expectError(mutate("length: 0.15", "length: 0"), {"segments[0].length: must be > 0 m"});
  expectError(mutate("length: 0.15", "length: abc"), {"segments[0].length: must be a number", "abc"});
  expectError(mutate("length: 0.15", "length: .nan"), {"segments[0].length: must be finite"});
  expectError(mutate("length: 0.15", "length: [1, 2]"), {"segments[0].length: must be a number"});
  expectError(mutate("disk_radius: 0.032", "disk_radius: -1"), {"segments[0].disk_radius: must be > 0"});
  expectError(mutate("disk_count: 6", "disk_count: 0"), {"segments[0].disk_count: must be >= 1"});
  expectError(mutate("disk_count: 6", "disk_count: 2.5"), {"segments[0].disk_count: must be an integer"});
  expectError(mutate("theta_max: 2.0", "theta_max: 4"), {"segments[0].theta_max: must be in (0, pi]"});
  expectError(mutate("theta_max: 2.0", "theta_max: -1"), {"segments[0].theta_max"});
  expectError(mutate("tendon_hole_radius: 0.027", "tendon_hole_radius: 0.05"),
              {"segments[0].tendon_hole_radius: must not exceed disk_radius"});
  expectError(mutate("tendon_angles_deg: [0, 90, 180, 270]", "tendon_angles_deg: []"),
              {"segments[0].tendon_angles_deg: must list at least one tendon"});
  expectError(mutate("tendon_angles_deg: [0, 90, 180, 270]", "tendon_angles_deg: [0, 180]"),
              {"segments[0].tendon_angles_deg: needs two tendons at non-parallel angles"});
  expectError(mutate("tendon_angles_deg: [0, 90, 180, 270]", "tendon_angles_deg: [0, x, 180]"),
              {"segments[0].tendon_angles_deg[1]: must be a number"});
  expectError(mutate("theta_max: 2.0}", "theta_max: 2.0, lenght: 3}"), {"segments[0].lenght: unknown key"});
  expectError(mutate("base:", "bsae:"), {"bsae: unknown key"});
  expectError(mutate("rpy: [0, 0, 0]", "rpy: [0, 0]"), {"base.rpy: must have 3 elements"});
  expectError(mutate("rpy: [0, 0, 0]", "rpy: [0, 0, 0], quaternion: [0, 0, 0, 1]"), {"base: give either"});
  expectError(mutate("rpy: [0, 0, 0]", "quaternion: [0, 0, 0, 2]"), {"base.quaternion: must be a unit quaternion"});
  expectError(mutate("rpy: [0, 0, 0]", "quaternion: [0, 0, 0, 0]"), {"base.quaternion: must be a unit quaternion"});
  expectError(mutate("position: [0, 0, 0]", "position: [0, .inf, 0]"), {"base.position[1]: must be finite"});
  // Problems in two segments are all reported at once.
  std::string two = mutate("length: 0.15", "length: -1");
  two.replace(two.rfind("disk_count: 6"), 13, "disk_count: -2");
  expectError(two, {"segments[0].length", "segments[1].disk_count"});
}

TEST(RobotModelConstruction, RejectsBadParamsDirectly) {
  SegmentParams s;
  s.length = 0.1;
  s.disk_radius = 0.01;
  s.disk_count = 2;
  s.tendon_hole_radius = 0.008;
  s.tendon_angles = {0.0, 1.0};
  s.theta_max = 1.0;
  EXPECT_NO_THROW(RobotModel({s}));
  SegmentParams bad = s;
  bad.length = std::nan("");
  EXPECT_THROW(RobotModel({s, bad}), ConfigError);
  Frame base;
  base.R(0, 0) = 2.0;
  EXPECT_THROW(RobotModel({s}, base), ConfigError);
}
