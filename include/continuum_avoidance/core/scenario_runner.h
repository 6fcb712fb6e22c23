#pragma once
/// \file scenario_runner.h
/// \brief The offline runner: a scenario through the tracker with the robot following each solution exactly
/// (kinematic simulation, no ROS), one row per control step, and the run's summary.

#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "continuum_avoidance/core/scenario.h"

namespace continuum_avoidance {

/// \brief One control step of a run.
struct RunRow {
  int step = 0;
  double t = 0.0;                                  ///< [s] time at which the row's configuration is in place
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< [m] target (region mode: the region's centre)
  StepResult result;
};

/// \brief Statistics of a run (the summary JSON of `cr_cli track`).
struct RunSummary {
  size_t steps = 0;
  double error_mean = 0, error_max = 0;                    ///< [m] over all steps
  double error_tracking_mean = 0, error_tracking_max = 0;  ///< [m] over TRACKING steps (0 if none)
  double min_clearance = 0;                                ///< [m] minimum over all steps
  int margin_violations = 0;     ///< steps whose min_clearance < safety_margin
  double solve_median_us = 0, solve_p99_us = 0, solve_max_us = 0;
  double evaluations_mean = 0;
  std::map<std::string, int> status_counts;  ///< by status name, every status listed
};

/// \brief Runs the scenario; `on_step` (optional) sees every row as it is produced. `options` overrides the
/// scenario's tracker options if non-null.
std::vector<RunRow> runScenario(const Scenario& scenario, const TrackerOptions* options = nullptr,
                                const std::function<void(const RunRow&)>& on_step = nullptr);

/// \brief Summary statistics of a run.
RunSummary summarize(const std::vector<RunRow>& rows, double safety_margin);

/// \brief Writes the CSV (header `step,t,target_x,...,theta_n,phi_n`).
void writeCsv(std::ostream& os, const std::vector<RunRow>& rows, int num_segments);

/// \brief The summary as JSON.
std::string summaryJson(const RunSummary& s);

}  // namespace continuum_avoidance
