// cr_cli track: a scenario through the tracker with no ROS master (kinematic simulation), CSV + summary JSON.
#include <fstream>
#include <iostream>

#include "cli.h"
#include "continuum_avoidance/core/scenario_runner.h"

namespace continuum_avoidance {
namespace cli {
namespace {

int runTrack(const Args& args) {
  args.allowOnly({"out", "summary", "quiet"});
  if (args.positional().size() != 1) throw UsageError("expected exactly one SCENARIO.yaml argument");
  const std::string out = args.required("out");
  const Scenario sc = loadScenarioFile(args.positional()[0]);
  std::ofstream csv(out);
  if (!csv) throw UsageError("cannot write --out file '" + out + "'");
  std::ofstream js;
  if (args.has("summary")) {
    js.open(args.required("summary"));
    if (!js) throw UsageError("cannot write --summary file '" + args.required("summary") + "'");
  }
  const std::vector<RunRow> rows = runScenario(sc);
  writeCsv(csv, rows, sc.robot->numSegments());
  const RunSummary s = summarize(rows, sc.tracker.safety_margin);
  const std::string json = summaryJson(s);
  if (js.is_open()) js << json;
  if (!args.has("quiet")) {
    std::cout << "scenario " << sc.name << ": " << s.steps << " steps, dt " << sc.tracker.dt << " s\n" << json;
  }
  return 0;
}

const Registrar reg({"track", "track SCENARIO.yaml --out run.csv [--summary summary.json] [--quiet]",
                     "runs the tracker over a scenario (the robot follows each solution exactly) and writes one CSV "
                     "row per control step and a summary JSON",
                     runTrack, {"quiet"}});

}  // namespace
}  // namespace cli
}  // namespace continuum_avoidance
