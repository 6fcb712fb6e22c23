// Parameter loading: every missing/invalid key is named, all at once; relations between keys are checked.
#include <gtest/gtest.h>

#include "continuum_avoidance/ros/distance_node.h"
#include "continuum_avoidance/ros/params.h"
#include "continuum_avoidance/ros/tracker_node.h"

namespace continuum_avoidance {
namespace {

XmlRpc::XmlRpcValue goodTracker() {
  XmlRpc::XmlRpcValue p;
  p["robot_file"] = std::string(CA_PACKAGE_DIR) + "/config/robot.yaml";
  p["world_frame"] = "world";
  p["rate"] = 100;  // an integer where a double is expected is fine
  p["target_timeout"] = 0.2;
  p["obstacle_timeout"] = 0.5;
  p["configuration_timeout"] = 0.2;
  p["resync_threshold"] = 0.2;
  p["safety_margin"] = 0.005;
  p["max_step"] = 0.05;
  p["max_tip_speed"] = 0.5;
  p["tracking_tolerance"] = 1e-4;
  p["regularization"] = 1e-6;
  p["max_evaluations"] = 100;
  p["max_time"] = 0.002;
  return p;
}

bool mentions(const ParamReader& r, const std::string& s) { return r.report().find(s) != std::string::npos; }

TEST(Params, GoodTrackerSetLoads) {
  ParamReader r(goodTracker(), "/tracker_node");
  const TrackerNodeOptions o = TrackerNodeOptions::load(r);
  EXPECT_TRUE(r.ok()) << r.report();
  EXPECT_DOUBLE_EQ(o.rate, 100.0);
  EXPECT_DOUBLE_EQ(o.tracker.dt, 0.01);
  EXPECT_DOUBLE_EQ(o.tracker.safety_margin, 0.005);
  EXPECT_TRUE(o.step_on_target);
  EXPECT_EQ(o.cpu_dma_latency, -1);  // optional: no CPU wake-up latency request unless asked
}

TEST(Params, CpuDmaLatencyRange) {
  for (const int v : {-1, 0, 50}) {
    XmlRpc::XmlRpcValue p = goodTracker();
    p["cpu_dma_latency"] = v;
    ParamReader r(p, "/t");
    EXPECT_EQ(TrackerNodeOptions::load(r).cpu_dma_latency, v);
    EXPECT_TRUE(r.ok()) << r.report();
  }
  XmlRpc::XmlRpcValue p = goodTracker();
  p["cpu_dma_latency"] = -2;
  ParamReader r(p, "/t");
  TrackerNodeOptions::load(r);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(mentions(r, "/t/cpu_dma_latency: must be")) << r.report();
  XmlRpc::XmlRpcValue q = goodTracker();
  q["cpu_dma_latency"] = "poll";
  ParamReader r2(q, "/t");
  TrackerNodeOptions::load(r2);
  EXPECT_TRUE(mentions(r2, "/t/cpu_dma_latency: must be an integer")) << r2.report();
}

TEST(Params, EveryProblemIsNamedAtOnce) {
  XmlRpc::XmlRpcValue p = goodTracker();
  p["safety_margin"] = -0.01;
  p["rate"] = "fast";
  p["max_evaluations"] = 1.5;
  p["safty_margin"] = 0.01;
  XmlRpc::XmlRpcValue q;
  for (auto it = p.begin(); it != p.end(); ++it)
    if (it->first != "obstacle_timeout") q[it->first] = it->second;
  ParamReader r(q, "/tracker_node/");
  TrackerNodeOptions::load(r);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.problems().size(), 5u) << r.report();
  EXPECT_TRUE(mentions(r, "/tracker_node/safety_margin: must be in (0, 1] (got -0.01)")) << r.report();
  EXPECT_TRUE(mentions(r, "/tracker_node/rate: must be a number")) << r.report();
  EXPECT_TRUE(mentions(r, "/tracker_node/max_evaluations: must be an integer")) << r.report();
  EXPECT_TRUE(mentions(r, "/tracker_node/obstacle_timeout: missing")) << r.report();
  EXPECT_TRUE(mentions(r, "/tracker_node/safty_margin: unknown parameter")) << r.report();
}

TEST(Params, RelationsBetweenKeys) {
  XmlRpc::XmlRpcValue p = goodTracker();
  p["rate"] = 1000.0;
  p["max_time"] = 0.002;  // longer than the 1 ms period
  p["target_timeout"] = 0.0005;
  p["broad_phase_cutoff"] = 0.004;  // below the 5 mm margin
  ParamReader r(p, "/t");
  TrackerNodeOptions::load(r);
  EXPECT_TRUE(mentions(r, "max_time: must be < the control period")) << r.report();
  EXPECT_TRUE(mentions(r, "target_timeout: must be >= the control period")) << r.report();
  EXPECT_TRUE(mentions(r, "broad_phase_cutoff: must be > safety_margin")) << r.report();
}

TEST(Params, NonFiniteAndExponentStrings) {
  XmlRpc::XmlRpcValue p = goodTracker();
  p["safety_margin"] = std::numeric_limits<double>::quiet_NaN();
  p["regularization"] = "1e-06";  // what YAML 1.1 makes of 1e-06
  ParamReader r(p, "/t");
  TrackerNodeOptions::load(r);
  EXPECT_TRUE(mentions(r, "safety_margin: must be finite")) << r.report();
  EXPECT_TRUE(mentions(r, "regularization: must be a number (got the string '1e-06': YAML 1.1")) << r.report();
}

TEST(Params, ScenarioFileReplacesRobotFile) {
  XmlRpc::XmlRpcValue p = goodTracker();
  XmlRpc::XmlRpcValue q;
  for (auto it = p.begin(); it != p.end(); ++it)
    if (it->first != "robot_file") q[it->first] = it->second;
  {
    ParamReader r(q, "/t");
    TrackerNodeOptions::load(r);
    EXPECT_TRUE(mentions(r, "robot_file: missing")) << r.report();
  }
  q["scenario_file"] = "sim1_sphere";
  ParamReader r(q, "/t");
  TrackerNodeOptions::load(r);
  EXPECT_TRUE(r.ok()) << r.report();
}

TEST(Params, OptionalKeysKeepTheirDefaultsAndAreStillChecked) {
  XmlRpc::XmlRpcValue p;
  p["robot_file"] = "r.yaml";
  p["world_frame"] = "world";
  p["safety_margin"] = 0.005;
  p["obstacle_timeout"] = 0.5;
  {
    ParamReader r(p, "/d");
    const DistanceNodeOptions o = DistanceNodeOptions::load(r);
    EXPECT_TRUE(r.ok()) << r.report();
    EXPECT_DOUBLE_EQ(o.max_rate, 100.0);
    EXPECT_EQ(o.distance.pieces_per_segment, DistanceOptions().pieces_per_segment);
  }
  p["pieces_per_segment"] = 0;
  ParamReader r(p, "/d");
  DistanceNodeOptions::load(r);
  EXPECT_TRUE(mentions(r, "pieces_per_segment: must be in [1, 1000] (got 0)")) << r.report();
}

TEST(Params, EmptyParameterSet) {
  XmlRpc::XmlRpcValue none;  // a node started without any private parameter
  ParamReader r(none, "/t");
  TrackerNodeOptions::load(r);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(mentions(r, "/t/safety_margin: missing"));
  EXPECT_TRUE(mentions(r, "/t/world_frame: missing"));
}

TEST(Params, ScenarioPaths) {
  EXPECT_EQ(resolveScenarioPath("sim1_sphere"), std::string(CA_PACKAGE_DIR) + "/config/scenarios/sim1_sphere.yaml");
  EXPECT_EQ(resolveScenarioPath("/x/y.yaml"), "/x/y.yaml");
  EXPECT_EQ(resolveScenarioPath("mine.yaml"), "mine.yaml");
}

}  // namespace
}  // namespace continuum_avoidance
