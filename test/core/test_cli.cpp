// cr_cli fk: its JSON agrees with the library, and bad arguments exit with code 2 and a message.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <regex>
#include <string>

#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/tendon_map.h"
#include "cli_util.h"
#include "test_util.h"

using namespace continuum_avoidance;

namespace {
using test::CliResult;
CliResult run(const std::string& args) { return test::runCli(args); }

/// Numbers of the JSON array that follows "key": in `json` (flattened).
std::vector<double> numbersAfter(const std::string& json, const std::string& key) {
  const auto pos = json.find("\"" + key + "\":");
  EXPECT_NE(pos, std::string::npos) << key;
  int depth = 0;
  size_t i = json.find('[', pos), end = i;
  for (; end < json.size(); ++end) {
    if (json[end] == '[') ++depth;
    if (json[end] == ']' && --depth == 0) break;
  }
  const std::string arr = json.substr(i, end - i + 1);
  std::vector<double> v;
  std::regex num(R"(-?[0-9][0-9.eE+-]*)");
  for (auto it = std::sregex_iterator(arr.begin(), arr.end(), num); it != std::sregex_iterator(); ++it)
    v.push_back(std::stod(it->str()));
  return v;
}
}  // namespace

TEST(CrCliFk, JsonMatchesLibrary) {
  const CliResult r = run("fk --q \"0.5 0.3 0.2 -1 1.1 2.5\"");
  ASSERT_EQ(r.code, 0) << r.out;
  const RobotModel m = test::prototype();
  KinematicsData d(m);
  Eigen::VectorXd q(6);
  q << 0.5, 0.3, 0.2, -1, 1.1, 2.5;
  forwardKinematics(m, d, q);
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, 6);
  tipJacobian(m, d, Chart::ThetaPhi, &J, nullptr);
  const auto tip = numbersAfter(r.out, "position");
  ASSERT_EQ(tip.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(tip[i], d.tip().p[i], 1e-11);
  const auto rot = numbersAfter(r.out, "rotation");
  ASSERT_EQ(rot.size(), 9u);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(rot[i], d.tip().R(i / 3, i % 3), 1e-11);
  const auto jac = numbersAfter(r.out, "jacobian_tip");
  ASSERT_EQ(jac.size(), 18u);
  for (int i = 0; i < 18; ++i) EXPECT_NEAR(jac[i], J(i / 6, i % 6), 1e-11);
  EXPECT_EQ(numbersAfter(r.out, "segment_ends").size(), 9u);
  EXPECT_EQ(numbersAfter(r.out, "disks").size(), 54u);
  const auto dl = numbersAfter(r.out, "tendon_displacements");
  ASSERT_EQ(dl.size(), 12u);
  Eigen::VectorXd dle(12);
  TendonMap(m).jointToActuator(q, dle);
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(dl[i], dle[i], 1e-12);
}

TEST(CrCliFk, BadArgumentsExitWithCode2AndAMessage) {
  struct Case {
    std::string args, needle;
  };
  const std::vector<Case> cases = {
      {"", "usage"},
      {"nosuchcommand", "unknown command 'nosuchcommand'"},
      {"fk", "missing required option --q"},
      {"fk --q", "needs a value"},
      {"fk --q \"0.1 0.2\"", "--q needs 6 numbers"},
      {"fk --q \"0.1 0.2 0.1 x 0 0\"", "'x' is not a number"},
      {"fk --q \"0.1 0.2 0.1 nan 0 0\"", "not finite"},
      {"fk --q \"3 0 0 0 0 0\"", "theta_1 = 3 rad is outside"},
      {"fk --q \"-0.1 0 0 0 0 0\"", "outside"},
      {"fk --q \"0 0 0 0 0 0\" --bogus 1", "unknown option --bogus"},
      {"fk --robot /nonexistent.yaml --q \"0 0 0 0 0 0\"", "/nonexistent.yaml: cannot open file"},
  };
  for (const auto& c : cases) {
    const CliResult r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.needle), std::string::npos) << c.args << "\n" << r.out;
  }
}
