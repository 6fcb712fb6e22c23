#include "continuum_avoidance/core/scenario_runner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace continuum_avoidance {

std::vector<RunRow> runScenario(const Scenario& sc, const TrackerOptions* options,
                                const std::function<void(const RunRow&)>& on_step) {
  Tracker tracker(*sc.robot, options ? *options : sc.tracker);
  tracker.reset(sc.initial_configuration);
  const double dt = tracker.options().dt;
  const bool region = sc.trajectory_type == "region";
  std::vector<RunRow> rows;
  rows.reserve(sc.steps());
  for (size_t k = 0; k < sc.steps(); ++k) {
    RunRow row;
    row.step = static_cast<int>(k);
    row.t = (k + 1) * dt;
    if (region) {
      row.target = sc.regions[k].center;
      row.result = tracker.stepRegion(sc.regions[k], sc.scene.obstacles, row.t);
    } else {
      row.target = sc.targets[k];
      row.result = tracker.step(sc.targets[k], sc.scene.obstacles, row.t);
    }
    // Kinematic simulation: the robot follows the commanded configuration exactly.
    tracker.reset(row.result.q);
    if (on_step) on_step(row);
    rows.push_back(std::move(row));
  }
  return rows;
}

namespace {
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double idx = p * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(idx)), hi = static_cast<size_t>(std::ceil(idx));
  return v[lo] + (v[hi] - v[lo]) * (idx - lo);
}

std::string fmt(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

std::string jnum(double v) { return std::isfinite(v) ? fmt(v) : (std::isnan(v) ? "null" : (v > 0 ? "1e308" : "-1e308")); }
}  // namespace

RunSummary summarize(const std::vector<RunRow>& rows, double safety_margin) {
  RunSummary s;
  s.steps = rows.size();
  for (int st = 0; st <= static_cast<int>(TrackStatus::INVALID_INPUT); ++st)
    s.status_counts[trackStatusName(static_cast<TrackStatus>(st))] = 0;
  std::vector<double> times;
  double sum = 0, sum_tr = 0, evals = 0;
  int n_tr = 0;
  s.min_clearance = HUGE_VAL;
  for (const RunRow& r : rows) {
    const StepResult& x = r.result;
    sum += x.error;
    s.error_max = std::max(s.error_max, x.error);
    if (x.status == TrackStatus::TRACKING) {
      sum_tr += x.error;
      s.error_tracking_max = std::max(s.error_tracking_max, x.error);
      ++n_tr;
    }
    s.min_clearance = std::min(s.min_clearance, x.min_clearance);
    if (x.min_clearance < safety_margin) ++s.margin_violations;
    times.push_back(x.solve_time_us);
    evals += x.evaluations;
    ++s.status_counts[trackStatusName(x.status)];
  }
  if (!rows.empty()) {
    s.error_mean = sum / rows.size();
    s.evaluations_mean = evals / rows.size();
  }
  if (n_tr) s.error_tracking_mean = sum_tr / n_tr;
  s.solve_median_us = percentile(times, 0.5);
  s.solve_p99_us = percentile(times, 0.99);
  s.solve_max_us = times.empty() ? 0.0 : *std::max_element(times.begin(), times.end());
  return s;
}

void writeCsv(std::ostream& os, const std::vector<RunRow>& rows, int n) {
  os << "step,t,target_x,target_y,target_z,tip_x,tip_y,tip_z,error,min_clearance,solve_time_us,evaluations,status";
  for (int k = 1; k <= n; ++k) os << ",theta_" << k << ",phi_" << k;
  os << "\n";
  for (const RunRow& r : rows) {
    const StepResult& x = r.result;
    os << r.step << "," << fmt(r.t) << "," << fmt(r.target.x()) << "," << fmt(r.target.y()) << "," << fmt(r.target.z())
       << "," << fmt(x.tip.x()) << "," << fmt(x.tip.y()) << "," << fmt(x.tip.z()) << "," << fmt(x.error) << ","
       << fmt(x.min_clearance) << "," << fmt(x.solve_time_us) << "," << x.evaluations << "," << trackStatusName(x.status);
    for (int j = 0; j < 2 * n; ++j) os << "," << fmt(x.q[j]);
    os << "\n";
  }
}

std::string summaryJson(const RunSummary& s) {
  std::ostringstream o;
  o << "{\n  \"steps\": " << s.steps << ",\n  \"error_mean\": " << jnum(s.error_mean)
    << ",\n  \"error_max\": " << jnum(s.error_max) << ",\n  \"error_tracking_mean\": " << jnum(s.error_tracking_mean)
    << ",\n  \"error_tracking_max\": " << jnum(s.error_tracking_max) << ",\n  \"min_clearance\": " << jnum(s.min_clearance)
    << ",\n  \"margin_violations\": " << s.margin_violations << ",\n  \"solve_time_us\": {\"median\": "
    << jnum(s.solve_median_us) << ", \"p99\": " << jnum(s.solve_p99_us) << ", \"max\": " << jnum(s.solve_max_us)
    << "},\n  \"evaluations_mean\": " << jnum(s.evaluations_mean) << ",\n  \"status_counts\": {";
  bool first = true;
  for (const auto& kv : s.status_counts) {
    o << (first ? "" : ", ") << "\"" << kv.first << "\": " << kv.second;
    first = false;
  }
  o << "}\n}\n";
  return o.str();
}

}  // namespace continuum_avoidance
