// Every shipped scenario as a regression test (offline runner), checked by an independent exact-tube checker;
// the summary against the CSV; scenario-file errors; cr_cli track.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <sys/wait.h>
#include <dirent.h>
#include <fstream>
#include <map>
#include <sstream>

#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/core/scenario_runner.h"
#include "exact_checker.h"
#include "test_util.h"

using namespace continuum_avoidance;

namespace {

std::string scenarioDir() { return std::string(CA_PACKAGE_DIR) + "/config/scenarios"; }

std::vector<std::string> shippedScenarios() {
  std::vector<std::string> names;
  DIR* d = opendir(scenarioDir().c_str());
  if (!d) return names;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n.size() > 5 && n.substr(n.size() - 5) == ".yaml") names.push_back(n.substr(0, n.size() - 5));
  }
  closedir(d);
  std::sort(names.begin(), names.end());
  return names;
}

/// The runs are shared by the tests of one scenario (each run takes a fraction of a second).
const std::vector<RunRow>& runOf(const std::string& name, Scenario** sc_out) {
  static std::map<std::string, std::pair<Scenario, std::vector<RunRow>>> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    Scenario sc = loadScenarioFile(scenarioDir() + "/" + name + ".yaml");
    // The evaluation cap, not the wall clock, bounds each step: a loaded machine must not change the run.
    TrackerOptions o = sc.tracker;
    o.max_time = 1.0;
    std::vector<RunRow> rows = runScenario(sc, &o);
    it = cache.emplace(name, std::make_pair(std::move(sc), std::move(rows))).first;
  }
  *sc_out = &it->second.first;
  return it->second.second;
}

class ShippedScenario : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST(Scenarios, AllFiveOfThePaperAreShipped) {
  const auto names = shippedScenarios();
  for (const char* n : {"sim1_sphere", "sim2a_multiple_obstacles", "sim2b_window_heart", "sim3_dynamic_ball",
                        "lab_box_circle"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
}

TEST_P(ShippedScenario, ZeroMarginViolationsByTheExactChecker) {
  Scenario* sc;
  const auto& rows = runOf(GetParam(), &sc);
  ASSERT_EQ(rows.size(), sc->steps());
  int violations = 0;
  double worst = HUGE_VAL;
  for (const RunRow& r : rows) {
    const double c = test::exactMinClearance(*sc->robot, r.result.q, sc->scene.obstacles, r.t);
    worst = std::min(worst, c);
    if (c < sc->tracker.safety_margin) {
      ++violations;
      ADD_FAILURE() << GetParam() << " step " << r.step << ": exact clearance " << c << " < margin";
    }
    // The tracker's reported clearance is conservative.
    EXPECT_LE(r.result.min_clearance, c + 1e-6) << "step " << r.step;
    ASSERT_NE(r.result.status, TrackStatus::INVALID_INPUT) << r.result.message;
  }
  EXPECT_EQ(violations, 0);
  RecordProperty("worst_exact_clearance_m", std::to_string(worst));
}

TEST_P(ShippedScenario, TrackingStepsAreWithinATenthOfAMillimetre) {
  Scenario* sc;
  const auto& rows = runOf(GetParam(), &sc);
  KinematicsData d(*sc->robot);
  int tracking = 0;
  for (const RunRow& r : rows) {
    if (r.result.status != TrackStatus::TRACKING) continue;
    ++tracking;
    // Recomputed from the configuration, not taken from the tracker's report.
    forwardKinematics(*sc->robot, d, r.result.q, false);
    double err;
    if (sc->trajectory_type == "region") {
      const Region& reg = sc->regions[r.step];
      const Eigen::Vector3d lo = reg.center - 0.5 * reg.size, hi = reg.center + 0.5 * reg.size;
      err = (d.tip().p - d.tip().p.cwiseMax(lo).cwiseMin(hi)).norm();
    } else {
      err = (d.tip().p - r.target).norm();
    }
    EXPECT_LE(err, 1e-4) << "step " << r.step;
  }
  // Most of the path is tracked: every scenario reaches TRACKING on a majority of its steps.
  EXPECT_GT(tracking, static_cast<int>(rows.size() / 2)) << GetParam();
}

TEST_P(ShippedScenario, TargetsInsideObstaclesAreBlocked) {
  Scenario* sc;
  const auto& rows = runOf(GetParam(), &sc);
  if (sc->trajectory_type == "region") GTEST_SKIP() << "region mode has no point targets";
  int inside = 0, blocked = 0;
  for (const RunRow& r : rows) {
    double sd = HUGE_VAL;
    for (const Obstacle& o : sc->scene.obstacles) sd = std::min(sd, test::exactObstacleDistance(o, r.t, r.target));
    if (sd >= 0.0) continue;
    ++inside;
    EXPECT_NE(r.result.status, TrackStatus::TRACKING) << "step " << r.step;
    if (r.result.status == TrackStatus::BLOCKED) ++blocked;
  }
  if (inside > 0) {
    EXPECT_GE(blocked, inside * 9 / 10) << GetParam() << ": " << blocked << " of " << inside;
  }
  if (GetParam() == "sim1_sphere") {
    EXPECT_GT(inside, 0) << "sim1 must have targets inside the sphere";
  }
}

TEST_P(ShippedScenario, SummaryEqualsTheCsv) {
  Scenario* sc;
  const auto& rows = runOf(GetParam(), &sc);
  std::ostringstream csv;
  writeCsv(csv, rows, sc->robot->numSegments());
  const RunSummary s = summarize(rows, sc->tracker.safety_margin);
  // Recompute from the CSV text.
  std::istringstream in(csv.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("step,t,target_x,target_y,target_z,tip_x,tip_y,tip_z,error,min_clearance,solve_time_us,"
                       "evaluations,status,theta_1,phi_1",
                       0),
            0u);
  size_t n = 0;
  double emax = 0, esum = 0, cmin = HUGE_VAL;
  std::map<std::string, int> counts;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    ASSERT_EQ(f.size(), 13u + 2 * sc->robot->numSegments());
    const double e = std::stod(f[8]);
    esum += e;
    emax = std::max(emax, e);
    cmin = std::min(cmin, std::stod(f[9]));
    ++counts[f[12]];
    ++n;
  }
  EXPECT_EQ(n, s.steps);
  EXPECT_NEAR(emax, s.error_max, 1e-9);
  EXPECT_NEAR(esum / n, s.error_mean, 1e-9);
  EXPECT_NEAR(cmin, s.min_clearance, 1e-9);
  for (const auto& kv : counts) EXPECT_EQ(kv.second, s.status_counts.at(kv.first)) << kv.first;
  EXPECT_EQ(s.margin_violations, 0);
  const std::string js = summaryJson(s);
  EXPECT_NE(js.find("\"steps\": " + std::to_string(n)), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Shipped, ShippedScenario, ::testing::ValuesIn(shippedScenarios()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

// -------------------------------------------------------------------------------------------------------------------
// Scenario file errors
// -------------------------------------------------------------------------------------------------------------------

namespace {
const char* kGoodScenario = R"(name: t
dt: 0.01
safety_margin: 0.005
limits: {max_step: 0.05, max_tip_speed: 0.5}
initial_configuration: [0.1, 0, 0.1, 0, 0.1, 0]
trajectory: {type: circle, center: [0, 0, 0.4], radius: 0.05, normal: [0, 0, 1], points: 10}
obstacles:
  - {name: ball, type: sphere, radius: 0.05, position: [0.2, 0, 0.2]}
)";

std::string writeTemp(const std::string& text, const std::string& name) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

void expectScenarioError(const std::string& from, const std::string& to, const std::string& needle) {
  std::string s = kGoodScenario;
  const auto pos = s.find(from);
  ASSERT_NE(pos, std::string::npos) << from;
  s.replace(pos, from.size(), to);
  const std::string path = writeTemp(s, "bad_scenario.yaml");
  try {
    loadScenarioFile(path);
    ADD_FAILURE() << "no error for " << to;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << "'" << needle << "' not in:\n" << msg;
  }
}
}  // namespace

TEST(ScenarioFile, GoodFileLoadsWithDefaults) {
  const Scenario sc = loadScenarioFile(writeTemp(kGoodScenario, "good_scenario.yaml"));
  EXPECT_EQ(sc.steps(), 10u);
  EXPECT_EQ(sc.robot->numSegments(), 3);  // the package's robot by default
  EXPECT_EQ(sc.scene.obstacles.size(), 1u);
  EXPECT_NEAR((sc.targets[0] - Eigen::Vector3d(0.05, 0, 0.4)).norm(), 0.0, 1e-12);
  for (const auto& p : sc.targets) EXPECT_NEAR((p - Eigen::Vector3d(0, 0, 0.4)).norm(), 0.05, 1e-12);
}

TEST(ScenarioFile, TrajectoryShapes) {
  std::string s = kGoodScenario;
  const std::string circle = "trajectory: {type: circle, center: [0, 0, 0.4], radius: 0.05, normal: [0, 0, 1], points: 10}";
  auto with = [&](const std::string& traj) {
    std::string t = s;
    t.replace(t.find(circle), circle.size(), traj);
    return loadScenarioFile(writeTemp(t, "traj.yaml"));
  };
  const Scenario heart = with("trajectory: {type: heart, center: [0, 0, 0.4], size: 0.1, normal: [0, 0, 1], points: 200}");
  ASSERT_EQ(heart.targets.size(), 200u);
  double xmin = 1, xmax = -1, step_min = 1, step_max = 0;
  for (size_t i = 0; i < heart.targets.size(); ++i) {
    xmin = std::min(xmin, heart.targets[i].y());
    xmax = std::max(xmax, heart.targets[i].y());
    EXPECT_NEAR(heart.targets[i].z(), 0.4, 1e-12);
    const double st = (heart.targets[(i + 1) % 200] - heart.targets[i]).norm();
    step_min = std::min(step_min, st);
    step_max = std::max(step_max, st);
  }
  EXPECT_NEAR(xmax - xmin, 0.1, 2e-3);          // 0.1 m wide
  EXPECT_LT(step_max - step_min, 0.2 * step_max);  // resampled to nearly equal spacing
  const Scenario wp = with("trajectory: {type: waypoints, waypoints: [[0, 0, 0.4], [0.1, 0, 0.4], [0.1, 0.1, 0.4]], points_per_segment: 5}");
  ASSERT_EQ(wp.targets.size(), 11u);
  EXPECT_NEAR((wp.targets[5] - Eigen::Vector3d(0.1, 0, 0.4)).norm(), 0.0, 1e-12);
  const Scenario reg = with("trajectory: {type: region, center: [0, 0, 0.4], size: [0.1, 0.1, 0.1], steps: 7}");
  EXPECT_EQ(reg.steps(), 7u);
  EXPECT_EQ(reg.trajectory_type, "region");
}

TEST(ScenarioFile, EveryBadKeyIsNamed) {
  expectScenarioError("dt: 0.01", "dt: -1", "dt: must be in (0, 1] s");
  expectScenarioError("dt: 0.01", "dt: abc", "dt: must be a number");
  expectScenarioError("dt: 0.01\n", "", "dt: missing");
  expectScenarioError("safety_margin: 0.005", "safety_margin: -0.1", "safety_margin: must be >= 0");
  expectScenarioError("max_step: 0.05", "max_step: 0", "limits.max_step: must be > 0");
  expectScenarioError("max_tip_speed: 0.5", "max_tip_sped: 0.5", "limits.max_tip_sped: unknown key");
  expectScenarioError("initial_configuration: [0.1, 0, 0.1, 0, 0.1, 0]", "initial_configuration: [0.1, 0]",
                      "initial_configuration: must have 6 elements");
  expectScenarioError("initial_configuration: [0.1, 0, 0.1, 0, 0.1, 0]", "initial_configuration: [3, 0, 0.1, 0, 0.1, 0]",
                      "theta_1 must be in [0, theta_max]");
  expectScenarioError("type: circle", "type: spiral", "trajectory.type: unknown type 'spiral'");
  expectScenarioError("radius: 0.05", "radius: -0.05", "trajectory.radius: must be > 0");
  expectScenarioError("points: 10", "points: 2", "trajectory.points: must be >= 3");
  expectScenarioError("normal: [0, 0, 1]", "normal: [0, 0, 0]", "trajectory.normal: must be a non-zero vector");
  expectScenarioError("center: [0, 0, 0.4]", "center: [0, 0]", "trajectory.center: must have 3 elements");
  expectScenarioError("trajectory:", "trajectry:", "trajectory: missing");
  expectScenarioError("obstacles:", "obstacls:", "obstacles: missing");
  expectScenarioError("radius: 0.05, position", "radius: -0.05, position", "ball");
  expectScenarioError("name: t\n", "name: t\nrobot: nonexistent_robot.yaml\n", "cannot open file");
  expectScenarioError("name: t\n", "name: t\nrobot_base: {position: [0, 0]}\n", "robot_base.position: must have 3 elements");
  try {
    loadScenarioFile("/nonexistent/scenario.yaml");
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scenario.yaml: cannot open file"), std::string::npos);
  }
}

TEST(CrCliTrack, WritesCsvAndSummaryAndRejectsBadInput) {
  const std::string sc = writeTemp(kGoodScenario, "cli_scenario.yaml");
  const std::string out = ::testing::TempDir() + "/cli_run.csv", js = ::testing::TempDir() + "/cli_summary.json";
  const std::string cli = CR_CLI_PATH;
  EXPECT_EQ(std::system((cli + " track " + sc + " --out " + out + " --summary " + js + " --quiet").c_str()), 0);
  std::ifstream in(out);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, 11);  // header + 10 steps
  std::ifstream j(js);
  std::stringstream jb;
  jb << j.rdbuf();
  EXPECT_NE(jb.str().find("\"steps\": 10"), std::string::npos) << jb.str();
  EXPECT_NE(jb.str().find("\"solve_time_us\""), std::string::npos);
  auto code = [](const std::string& c) { return WEXITSTATUS(std::system((c + " > /dev/null 2>&1").c_str())); };
  EXPECT_EQ(code(cli + " track " + sc), 2);                                  // --out missing
  EXPECT_EQ(code(cli + " track --out " + out), 2);                           // scenario missing
  EXPECT_EQ(code(cli + " track /nonexistent.yaml --out " + out), 2);         // bad file
  std::string bad = kGoodScenario;
  bad.replace(bad.find("dt: 0.01"), 8, "dt: -3");
  EXPECT_EQ(code(cli + " track " + writeTemp(bad, "cli_bad.yaml") + " --out " + out), 2);
}
