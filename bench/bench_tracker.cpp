// Tracker benchmark: every shipped scenario through the offline runner, solve time per step (median, p99, max) and
// evaluations per step, side by side with the same tracker using forward-difference gradients (as the paper
// appears to have done), with the ratio. Prints a table; not a Google Benchmark (per-step distributions matter).
//
// usage: bench_tracker [--repeat N] [--filter SUBSTRING]   (other --benchmark_* flags are ignored)
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <ctime>
#include <string>
#include <vector>

#include "continuum_avoidance/core/scenario_runner.h"

using namespace continuum_avoidance;

namespace {
struct Stats {
  double median, p99, max, evals, tracking_err_max, pairs;
  int steps, tracking;
};

/// Thread CPU time [us]: a step whose wall time is far above it was preempted (the machine is shared).
double threadCpuUs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

/// One run; cpu receives each step's thread CPU time [us] (from the previous step's end: the runner's own per-step
/// work, a few us, is included).
std::vector<RunRow> runTimed(const Scenario& sc, const TrackerOptions* o, std::vector<double>& cpu) {
  double last = threadCpuUs();
  return runScenario(sc, o, [&](const RunRow&) {
    const double now = threadCpuUs();
    cpu.push_back(now - last);
    last = now;
  });
}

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
  std::printf("%-26s %6s %6s | %8s %8s %8s %7s %8s | %8s %8s %8s %7s | %7s | %9s %s\n", "scenario", "steps", "pairs",
              "median", "p99", "max", "evals", "cpu_max", "median", "p99", "max", "evals", "ratio", "err_trk", "TRACKING");
  for (const auto& f : files) {
    const Scenario sc = loadScenarioFile(dir + "/" + f);
    TrackerOptions fd = sc.tracker;
    fd.finite_difference_gradients = true;
    // Every step of every repeat goes into the distribution (no best-of selection).
    std::vector<RunRow> ra, rb;
    std::vector<double> cpu_a, cpu_b;
    for (int r = 0; r < repeat; ++r) {
      auto x = runTimed(sc, nullptr, cpu_a);
      ra.insert(ra.end(), x.begin(), x.end());
      auto y = runTimed(sc, &fd, cpu_b);
      rb.insert(rb.end(), y.begin(), y.end());
    }
    const double cpu_max = *std::max_element(cpu_a.begin(), cpu_a.end());
    Stats a = stats(ra), b = stats(rb);
    a.steps /= repeat;
    a.tracking /= repeat;
    std::printf("%-26s %6d %6.1f | %8.1f %8.1f %8.1f %7.1f %8.1f | %8.1f %8.1f %8.1f %7.1f | %6.1fx | %6.2f um %d/%d\n",
                sc.name.c_str(), a.steps, a.pairs, a.median, a.p99, a.max, a.evals, cpu_max, b.median, b.p99, b.max,
                b.evals, b.median / a.median, a.tracking_err_max * 1e6, a.tracking, a.steps);
  }
  std::printf("targets: median <= 150 us, p99 <= 1000 us, max <= 3000 us; analytic >= 5x faster than finite "
              "differences (ratio of medians)\n");
  std::printf("cpu_max: largest thread CPU time of an analytic step [us]; a max far above it is preemption, not work. "
              "err_trk: largest tip error of a TRACKING step [um] (TRACKING means error <= tracking_tolerance)\n");
  return 0;
}
