// Tracker benchmark: every shipped scenario through the offline runner, solve time per step (median, p99, max) and
// evaluations per step, side by side with the same tracker using forward-difference gradients (as the paper
// appears to have done), with the ratio. Prints a table; not a Google Benchmark (per-step distributions matter).
//
// usage: bench_tracker [--repeat N] [--filter SUBSTRING]   (other --benchmark_* flags are ignored)
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <string>
#include <vector>

#include "continuum_avoidance/core/scenario_runner.h"

using namespace continuum_avoidance;

namespace {
struct Stats {
  double median, p99, max, evals, tracking_err_max, pairs;
  int steps, tracking;
};

Stats stats(const std::vector<RunRow>& rows) {
  std::vector<double> t;
  double ev = 0, emax = 0, pairs = 0;
  int tr = 0;
  for (const auto& r : rows) {
    t.push_back(r.result.solve_time_us);
    ev += r.result.evaluations;
    pairs += r.result.clearance_constraints;
    if (r.result.status == TrackStatus::TRACKING) {
      ++tr;
      emax = std::max(emax, r.result.error);
    }
  }
  std::sort(t.begin(), t.end());
  auto pct = [&](double p) { return t[static_cast<size_t>(p * (t.size() - 1))]; };
  return {pct(0.5), pct(0.99), t.back(), ev / rows.size(), emax, pairs / rows.size(), static_cast<int>(rows.size()), tr};
}
}  // namespace

int main(int argc, char** argv) {
  int repeat = 3;
  std::string filter;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--filter") && i + 1 < argc) filter = argv[++i];
  }
  const std::string dir = std::string(CA_PACKAGE_DIR) + "/config/scenarios";
  std::vector<std::string> files;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n.size() > 5 && n.substr(n.size() - 5) == ".yaml" && n.find(filter) != std::string::npos) files.push_back(n);
    }
    closedir(d);
  }
  std::sort(files.begin(), files.end());
  std::printf("Tracker per-step solve time [us], all steps of %d runs per scenario (analytic | forward differences)\n", repeat);
  std::printf("%-26s %6s %6s | %8s %8s %8s %7s | %8s %8s %8s %7s | %7s | %9s %s\n", "scenario", "steps", "pairs",
              "median", "p99", "max", "evals", "median", "p99", "max", "evals", "ratio", "err_trk", "TRACKING");
  for (const auto& f : files) {
    const Scenario sc = loadScenarioFile(dir + "/" + f);
    TrackerOptions fd = sc.tracker;
    fd.finite_difference_gradients = true;
    // Every step of every repeat goes into the distribution (no best-of selection).
    std::vector<RunRow> ra, rb;
    for (int r = 0; r < repeat; ++r) {
      auto x = runScenario(sc);
      ra.insert(ra.end(), x.begin(), x.end());
      auto y = runScenario(sc, &fd);
      rb.insert(rb.end(), y.begin(), y.end());
    }
    Stats a = stats(ra), b = stats(rb);
    a.steps /= repeat;
    a.tracking /= repeat;
    std::printf("%-26s %6d %6.1f | %8.1f %8.1f %8.1f %7.1f | %8.1f %8.1f %8.1f %7.1f | %6.1fx | %7.4f mm %d/%d\n",
                sc.name.c_str(), a.steps, a.pairs, a.median, a.p99, a.max, a.evals, b.median, b.p99, b.max, b.evals,
                b.median / a.median, a.tracking_err_max * 1e3, a.tracking, a.steps);
  }
  std::printf("targets: median <= 150 us, p99 <= 1000 us, max <= 3000 us; analytic >= 5x faster than finite "
              "differences (ratio of medians)\n");
  return 0;
}
