// cr_cli distance: its JSON agrees with the library (pair count, minimum, witness geometry), t moves obstacles,
// and bad arguments or files exit with code 2 and a message naming the problem.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <regex>
#include <string>

#include "continuum_avoidance/core/distance.h"
#include "cli_util.h"
#include "test_util.h"

using namespace continuum_avoidance;

namespace {
using test::CliResult;
CliResult run(const std::string& args) { return test::runCli(args); }
double numberAfter(const std::string& json, const std::string& key) {
  const auto pos = json.find("\"" + key + "\": ");
  EXPECT_NE(pos, std::string::npos) << key;
  return std::stod(json.substr(pos + key.size() + 4));
}
const std::string kScene = std::string(CA_PACKAGE_DIR) + "/config/scenes/example_scene.yaml";
}  // namespace

TEST(CrCliDistance, JsonMatchesLibrary) {
  const std::string q = "0.5 0.3 0.2 -1 1.1 2.5";
  for (double t : {0.0, 3.0}) {
    const CliResult r = run("distance --scene " + kScene + " --q \"" + q + "\" --t " + std::to_string(t));
    ASSERT_EQ(r.code, 0) << r.out;
    const RobotModel m = test::prototype();
    KinematicsData d(m);
    Eigen::VectorXd qq(6);
    qq << 0.5, 0.3, 0.2, -1, 1.1, 2.5;
    forwardKinematics(m, d, qq, true);
    DistanceOptions o;
    o.broad_phase_cutoff = 1e9;
    DistanceEvaluator ev(m, o);
    ev.setConfiguration(m, d);
    const Scene scene = loadSceneFile(kScene);
    DistanceResult res;
    ev.allPairs(m, d, scene.obstacles, t, false, Chart::UV, res);
    EXPECT_NEAR(numberAfter(r.out, "min_distance"), res.min_distance, 1e-11);
    // One JSON object per pair.
    const std::regex pair_re("\\{\"segment\": ");
    const auto n = std::distance(std::sregex_iterator(r.out.begin(), r.out.end(), pair_re), std::sregex_iterator());
    EXPECT_EQ(static_cast<size_t>(n), res.pairs.size() + 1);  // + min_pair
    const auto mp = r.out.find("\"min_pair\": ");
    ASSERT_NE(mp, std::string::npos);
    const std::string min_obstacle = scene.obstacles[res.pairs[res.min_pair].obstacle].name;
    EXPECT_NE(r.out.find("\"obstacle\": \"" + min_obstacle + "\"", mp), std::string::npos);
  }
  // Moving obstacles: the minimum depends on t.
  const CliResult a = run("distance --scene " + kScene + " --q \"" + q + "\" --t 0");
  const CliResult b = run("distance --scene " + kScene + " --q \"" + q + "\" --t 4");
  EXPECT_NE(numberAfter(a.out, "min_distance"), numberAfter(b.out, "min_distance"));
}

TEST(CrCliDistance, BadArgumentsAndFilesExitWithCode2AndAMessage) {
  const std::string bad_scene = ::testing::TempDir() + "/bad_scene.yaml";
  std::ofstream(bad_scene) << "obstacles:\n  - {name: ball, type: sphere, radius: -1, position: [0, 0, 0]}\n";
  struct Case {
    std::string args, needle;
  };
  const std::vector<Case> cases = {
      {"distance --q \"0 0 0 0 0 0\"", "missing required option --scene"},
      {"distance --scene " + kScene, "missing required option --q"},
      {"distance --scene " + kScene + " --q \"0 0\"", "--q needs 6 numbers"},
      {"distance --scene " + kScene + " --q \"0 0 0 0 0 x\"", "'x' is not a number"},
      {"distance --scene " + kScene + " --q \"3 0 0 0 0 0\"", "outside"},
      {"distance --scene " + kScene + " --q \"0 0 0 0 0 0\" --t nan", "not finite"},
      {"distance --scene " + kScene + " --q \"0 0 0 0 0 0\" --pieces 1", "pieces_per_segment"},
      {"distance --scene " + kScene + " --q \"0 0 0 0 0 0\" --bogus 1", "unknown option --bogus"},
      {"distance --scene /nonexistent/scene.yaml --q \"0 0 0 0 0 0\"", "/nonexistent/scene.yaml: cannot open file"},
      {"distance --scene " + bad_scene + " --q \"0 0 0 0 0 0\"", "ball.radius: must be a finite number > 0"},
  };
  for (const auto& c : cases) {
    const CliResult r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.needle), std::string::npos) << c.args << "\n" << r.out;
  }
}
