// Distance benchmarks: ns per (body piece, obstacle part) query for every shape, separated and overlapping, side by
// side with FCL's fcl::distance on the same pairs (ratio printed at the end); the full-body query (FK + pieces + all
// pieces vs 3 obstacles with the broad phase, with gradients); and the cover accuracy/speed table over
// (pieces per segment k, polygon sides m) that the defaults are chosen from.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "continuum_avoidance/core/body_cover.h"
#include "continuum_avoidance/core/distance.h"
#include "continuum_avoidance/core/gjk.h"
#include "continuum_avoidance/core/tracker.h"
#include "continuum_avoidance/core/part_shape.h"
#ifdef CA_HAVE_FCL
#include "../test/core/fcl_util.h"
#endif

using namespace continuum_avoidance;

namespace {
const RobotModel& model() {
  static const RobotModel m = RobotModel::fromYamlFile(std::string(CA_PACKAGE_DIR) + "/config/robot.yaml");
  return m;
}
std::mt19937 rng(7);
double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
Eigen::Vector3d randomUnit() {
  std::normal_distribution<double> N(0.0, 1.0);
  return Eigen::Vector3d(N(rng), N(rng), N(rng)).normalized();
}
Eigen::Matrix3d randomRotation() {
  Eigen::Quaterniond q(uni(-1, 1), uni(-1, 1), uni(-1, 1), uni(-1, 1));
  return q.normalized().toRotationMatrix();
}
Eigen::VectorXd randomUV() {
  Eigen::VectorXd q(6), uv(6);
  for (int k = 0; k < 3; ++k) q[2 * k] = uni(0.0, 2.0), q[2 * k + 1] = uni(-M_PI, M_PI);
  thetaPhiToUV(q, uv);
  return uv;
}

const std::vector<Eigen::Vector3d>& polytope32() {
  static const std::vector<Eigen::Vector3d> v = [] {
    std::vector<Eigen::Vector3d> p;
    for (int i = 0; i < 32; ++i) p.push_back(0.04 * randomUnit());
    return p;
  }();
  return v;
}

ConvexPart shapeOf(int s) {
  switch (s) {
    case 0: return spherePart(0.03);
    case 1: return boxPart(Eigen::Vector3d(0.06, 0.04, 0.08));
    case 2: return cylinderPart(0.03, 0.1);
    case 3: return capsulePart(0.02, 0.1);
    default: return convexPart(polytope32());
  }
}
const char* kShapeNames[] = {"sphere", "box", "cylinder", "capsule", "polytope32"};

/// One benchmark case: a configuration's piece and an obstacle pose near it.
struct Case {
  std::shared_ptr<DistanceEvaluator> ev;
  std::shared_ptr<KinematicsData> data;
  int piece;
  std::vector<Obstacle> obstacles;
};

/// 64 cases for shape s: separated (bounding-sphere gap 5-30 mm) or overlapping (obstacle centre near the piece).
std::vector<Case> makeCases(int s, bool overlapping, int k, int m) {
  std::vector<Case> cases;
  DistanceOptions o;
  o.pieces_per_segment = k;
  o.polygon_sides = m;
  o.warm_start = false;  // every query cold (as FCL's): the 64 cases are queried over and over
  for (int i = 0; i < 64; ++i) {
    Case c;
    c.ev = std::make_shared<DistanceEvaluator>(model(), o);
    c.data = std::make_shared<KinematicsData>(model());
    forwardKinematicsUV(model(), *c.data, randomUV(), true);
    c.ev->setConfiguration(model(), *c.data);
    c.piece = static_cast<int>(uni(0, c.ev->numPieces() - 1e-9));
    Eigen::Vector3d pc;
    double pr;
    c.ev->pieceBoundingSphere(c.piece, pc, pr);
    const ConvexPart part = shapeOf(s);
    const Eigen::Vector3d u = randomUnit();
    const Eigen::Vector3d center =
        overlapping ? Eigen::Vector3d(pc + 0.3 * pr * u) : Eigen::Vector3d(pc + (pr + part.bounding_radius + uni(0.005, 0.03)) * u);
    c.obstacles = {makeObstacle("o", {part}, Frame{randomRotation(), center})};
    cases.push_back(c);
  }
  return cases;
}

void BM_Pair(benchmark::State& st) {
  const int s = static_cast<int>(st.range(0));
  const bool overlap = st.range(1) != 0;
  const auto cases = makeCases(s, overlap, static_cast<int>(st.range(2)), static_cast<int>(st.range(3)));
  PairDistance pd;
  size_t i = 0;
  for (auto _ : st) {
    const Case& c = cases[i++ & 63];
    c.ev->pairDistance(model(), *c.data, c.piece, c.obstacles, 0, 0, 0.0, false, Chart::UV, pd);
    benchmark::DoNotOptimize(pd.distance);
  }
  st.SetLabel(std::string(kShapeNames[s]) + (overlap ? " overlapping" : " separated"));
}

void BM_PairWithGradient(benchmark::State& st) {
  const int s = static_cast<int>(st.range(0));
  const auto cases = makeCases(s, false, static_cast<int>(st.range(2)), static_cast<int>(st.range(3)));
  PairDistance pd;
  size_t i = 0;
  for (auto _ : st) {
    const Case& c = cases[i++ & 63];
    c.ev->pairDistance(model(), *c.data, c.piece, c.obstacles, 0, 0, 0.0, true, Chart::UV, pd);
    benchmark::DoNotOptimize(pd.gradient.data());
  }
  st.SetLabel(std::string(kShapeNames[s]) + " separated, with gradient");
}

#ifdef CA_HAVE_FCL
std::shared_ptr<fcl::CollisionGeometryd> fclShape(int s) {
  switch (s) {
    case 0: return std::make_shared<fcl::Sphered>(0.03);
    case 1: return std::make_shared<fcl::Boxd>(0.06, 0.04, 0.08);
    case 2: return std::make_shared<fcl::Cylinderd>(0.03, 0.1);
    case 3: return std::make_shared<fcl::Capsuled>(0.02, 0.1);
    default: return test::fclConvex(polytope32());
  }
}

/// The same pairs through fcl::distance (default libccd solver; signed distance for the overlapping ones).
void BM_FclPair(benchmark::State& st) {
  const int s = static_cast<int>(st.range(0));
  const bool overlap = st.range(1) != 0;
  const auto cases = makeCases(s, overlap, static_cast<int>(st.range(2)), static_cast<int>(st.range(3)));
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> pieces, obst;
  for (const auto& c : cases) {
    const PieceShape ps = c.ev->cover().shape(c.piece);
    std::vector<Eigen::Vector3d> v;
    for (int id = 0; id < 2 * ps.m; ++id) v.push_back(ps.vertex(id));
    pieces.push_back(std::make_unique<fcl::CollisionObjectd>(test::fclConvex(v), fcl::Transform3d::Identity()));
    const Frame& W = c.obstacles[0].pose;
    obst.push_back(std::make_unique<fcl::CollisionObjectd>(fclShape(s), test::fclPose(W.R, W.p)));
  }
  fcl::DistanceRequestd req(true, overlap);
  fcl::DistanceResultd res;
  size_t i = 0;
  for (auto _ : st) {
    const size_t j = i++ & 63;
    res.clear();
    fcl::distance(pieces[j].get(), obst[j].get(), req, res);
    benchmark::DoNotOptimize(res.min_distance);
  }
  st.SetLabel(std::string("FCL ") + kShapeNames[s] + (overlap ? " overlapping" : " separated"));
}
#endif

/// Full-body query: FK with derivatives + pieces + all pieces vs 3 obstacles (sphere, box, cylinder with 5-40 mm
/// clearance from the body), broad phase, gradients for every narrow-phase pair.
void BM_FullBody3Obstacles(benchmark::State& st) {
  DistanceOptions o;
  o.pieces_per_segment = static_cast<int>(st.range(0));
  o.polygon_sides = static_cast<int>(st.range(1));
  o.broad_phase_cutoff = 1e-3 * static_cast<double>(st.range(2));
  DistanceEvaluator ev(model(), o);
  KinematicsData d(model());
  struct Scenario {
    Eigen::VectorXd uv;
    std::vector<Obstacle> obstacles;
  };
  std::vector<Scenario> sc;
  // The same scenes for every cover and cut-off (rows are compared with each other): a fixed seed, and scenes kept
  // or rejected by the clearance of one reference cover (the default), not the row's own.
  rng.seed(7);
  DistanceOptions exact;
  exact.broad_phase_cutoff = 1e9;
  DistanceEvaluator check(model(), exact);
  DistanceResult tmp;
  const size_t kScenes = 256;  // scenes per run (the figure's scene-to-scene spread is then a few per cent)
  while (sc.size() < kScenes) {
    Scenario s;
    s.uv = randomUV();
    forwardKinematicsUV(model(), d, s.uv, true);
    check.setConfiguration(model(), d);
    for (int k = 0, tries = 0; k < 3 && tries < 200; ++tries) {
      // Place the obstacle near a random body point, and keep it if its clearance is 5-40 mm (a tracker keeps the
      // body clear, so penetrating pairs are not the common case).
      const ConvexPart part = shapeOf(k);
      const Frame F = frameAt(model(), d, uni(0.05, model().totalLength()));
      const Eigen::Vector3d u = randomUnit();
      const Obstacle ob = makeObstacle("o" + std::to_string(k), {part},
                                       Frame{randomRotation(), F.p + (0.032 + part.bounding_radius + uni(0.0, 0.04)) * u});
      check.allPairs(model(), d, {ob}, 0.0, false, Chart::UV, tmp);
      if (tmp.min_distance < 0.005 || tmp.min_distance > 0.04) continue;
      s.obstacles.push_back(ob);
      ++k;
    }
    if (s.obstacles.size() == 3) sc.push_back(s);
  }
  DistanceResult res;
  size_t i = 0;
  double narrow = 0;
  const bool tracking = st.range(3) != 0;
  Eigen::VectorXd uv(6), dir(6);
  dir << 0.3, -0.2, 0.5, 0.1, -0.4, 0.2;
  for (auto _ : st) {
    // Random: a new configuration and scene each call. Tracking: 16 calls per scene at configurations 1 mrad
    // apart (as the ~15 evaluations of one SLSQP control step), the same result buffer warm-starting GJK.
    const Scenario& s = sc[(tracking ? i >> 4 : i) % kScenes];
    uv = s.uv;
    if (tracking) uv += 1e-3 * static_cast<double>(i & 15) * dir;
    ++i;
    forwardKinematicsUV(model(), d, uv, true);
    ev.setConfiguration(model(), d);
    ev.allPairs(model(), d, s.obstacles, 0.0, true, Chart::UV, res);
    benchmark::DoNotOptimize(res.min_distance);
  }
  for (const auto& s : sc) {
    forwardKinematicsUV(model(), d, s.uv, true);
    ev.setConfiguration(model(), d);
    ev.allPairs(model(), d, s.obstacles, 0.0, true, Chart::UV, res);
    for (const auto& p : res.pairs) narrow += !p.culled;
  }
  st.counters["narrow_pairs"] = narrow / sc.size();
  st.counters["pairs"] = static_cast<double>(res.pairs.size());
}

/// setConfiguration() alone (after FK): the per-evaluation cost of rebuilding the pieces.
void BM_SetConfiguration(benchmark::State& st) {
  DistanceOptions o;
  o.pieces_per_segment = static_cast<int>(st.range(0));
  o.polygon_sides = static_cast<int>(st.range(1));
  DistanceEvaluator ev(model(), o);
  KinematicsData d(model());
  forwardKinematicsUV(model(), d, randomUV(), true);
  for (auto _ : st) {
    ev.setConfiguration(model(), d);
    benchmark::ClobberMemory();
  }
}

/// Measured over-approximation of the cover [m]: the largest distance from the exact tube of sampled piece points
/// (vertices, and points on segments between the two end polygons), at theta = theta_max (the worst case).
double measuredOverApproximation(int k, int m) {
  DistanceOptions o;
  o.pieces_per_segment = k;
  o.polygon_sides = m;
  DistanceEvaluator ev(model(), o);
  KinematicsData d(model());
  double worst = 0.0;
  for (int c = 0; c < 2; ++c) {
    Eigen::VectorXd q(6);
    for (int s = 0; s < 3; ++s) q[2 * s] = model().segment(s).theta_max, q[2 * s + 1] = uni(-M_PI, M_PI);
    forwardKinematics(model(), d, q, true);
    ev.setConfiguration(model(), d);
    for (int p = 0; p < ev.numPieces(); p += 3) {
      const PieceShape ps = ev.cover().shape(p);
      const int step = std::max(1, m / 12);
      for (int j = 0; j < m; j += step)
        for (int j2 = 0; j2 < m; j2 += step)
          for (double lam : {0.0, 0.5})
            worst = std::max(worst, exactTubeDistance(model(), d, (1 - lam) * ps.vertex(j) + lam * ps.vertex(m + j2), 120));
    }
  }
  return worst;
}

const std::vector<std::pair<int, int>> kCovers = {{8, 16}, {10, 16}, {10, 24}, {10, 32}, {11, 24}, {11, 32},
                                                  {12, 16}, {12, 20}, {12, 24}, {14, 20}, {16, 16}, {16, 24},
                                                  {8, 32}, {9, 32}};

/// Console output plus a record of every run's CPU time [ns] by name.
class Recorder : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ns, narrow;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs)
      if (r.run_type == Run::RT_Iteration) {
        // CPU time: on these shared machines the wall time also counts the time the process waits for a core.
        ns[r.benchmark_name()] = r.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(r.time_unit) * 1e9;
        auto it = r.counters.find("narrow_pairs");
        if (it != r.counters.end()) narrow[r.benchmark_name()] = it->second;
      }
    ConsoleReporter::ReportRuns(runs);
  }
};
}  // namespace

int main(int argc, char** argv) {
  const DistanceOptions def;
  const int K = def.pieces_per_segment, M = def.polygon_sides;
  for (int s = 0; s < 5; ++s) {
    for (int ov = 0; ov < 2; ++ov) {
      benchmark::RegisterBenchmark("Pair", BM_Pair)->Args({s, ov, K, M});
#ifdef CA_HAVE_FCL
      benchmark::RegisterBenchmark("FclPair", BM_FclPair)->Args({s, ov, K, M});
#endif
    }
    benchmark::RegisterBenchmark("PairWithGradient", BM_PairWithGradient)->Args({s, 0, K, M});
  }
  const int def_cut = static_cast<int>(std::lround(1e3 * def.broad_phase_cutoff));  // [mm]
  // The tracker's own cut-off: min(broad_phase_cutoff, safety_margin + candidate_cutoff + 0.005) with the shipped
  // defaults (tracker.cpp), 25 mm for the 5 mm margin of every shipped scenario.
  const TrackerOptions tdef;
  const int trk_cut = static_cast<int>(std::lround(
      1e3 * std::min(tdef.distance.broad_phase_cutoff, tdef.safety_margin + tdef.candidate_cutoff + 0.005)));
  for (const auto& km : kCovers) {
    benchmark::RegisterBenchmark("Pair", BM_Pair)->Args({0, 0, km.first, km.second});
    benchmark::RegisterBenchmark("Pair", BM_Pair)->Args({1, 0, km.first, km.second});
    benchmark::RegisterBenchmark("FullBody3Obstacles", BM_FullBody3Obstacles)->Args({km.first, km.second, 100, 0})->Unit(benchmark::kMicrosecond);
    if (km.first != K || km.second != M)  // the default's are registered below, with the other cut-offs
      for (int tracking : {0, 1})
        benchmark::RegisterBenchmark("FullBody3Obstacles", BM_FullBody3Obstacles)->Args({km.first, km.second, trk_cut, tracking})->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("SetConfiguration", BM_SetConfiguration)->Args({km.first, km.second});
  }
  std::vector<int> cuts = {100, 50, 30, 20, 10};
  for (int c : {def_cut, trk_cut})
    if (std::find(cuts.begin(), cuts.end(), c) == cuts.end()) cuts.push_back(c);
  std::sort(cuts.rbegin(), cuts.rend());
  const bool default_in_table = std::find(kCovers.begin(), kCovers.end(), std::make_pair(K, M)) != kCovers.end();
  for (int cut : cuts) {
    if (cut != 100 || !default_in_table)  // the table registers its covers' 100 mm random rows
      benchmark::RegisterBenchmark("FullBody3Obstacles", BM_FullBody3Obstacles)->Args({K, M, cut, 0})->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("FullBody3Obstacles", BM_FullBody3Obstacles)->Args({K, M, cut, 1})->Unit(benchmark::kMicrosecond);
  }
  benchmark::Initialize(&argc, argv);
  Recorder rec;
  benchmark::RunSpecifiedBenchmarks(&rec);

  auto get = [&](const std::string& name) {
    auto it = rec.ns.find(name);
    return it == rec.ns.end() ? -1.0 : it->second;
  };
  std::printf("\nPiece vs obstacle part, default cover k = %d, m = %d (CPU ns per query; FCL = fcl::distance on the same pairs)\n", K, M);
  std::printf("%-12s %-12s %10s %10s %8s\n", "shape", "case", "ours_ns", "fcl_ns", "fcl/ours");
  for (int s = 0; s < 5; ++s)
    for (int ov = 0; ov < 2; ++ov) {
      const std::string args = "/" + std::to_string(s) + "/" + std::to_string(ov) + "/" + std::to_string(K) + "/" + std::to_string(M);
      const double ours = get("Pair" + args), fcl = get("FclPair" + args);
      std::printf("%-12s %-12s %10.1f %10.1f %8.1f\n", kShapeNames[s], ov ? "overlapping" : "separated", ours, fcl,
                  ours > 0 && fcl > 0 ? fcl / ours : 0.0);
    }
  std::printf("\nCover accuracy/speed (theta = theta_max; over-approximation measured against the exact tube)\n");
  std::printf("(full body: random configurations at a 100 mm cut-off, and random / tracking at the tracker's %d mm)\n", trk_cut);
  std::printf("%4s %4s %12s %14s %12s %14s %14s %14s %12s\n", "k", "m", "over_mm", "sphere_pair_ns", "box_pair_ns",
              "full_body_us", "at_trk_cut_us", "trk_warm_us", "set_conf_ns");
  for (const auto& km : kCovers) {
    const std::string a = "/" + std::to_string(km.first) + "/" + std::to_string(km.second);
    if (get("Pair/0/0" + a) < 0.0) continue;  // filtered out (--benchmark_filter): skip the slow accuracy scan
    const std::string t = "FullBody3Obstacles" + a + "/" + std::to_string(trk_cut);
    std::printf("%4d %4d %12.3f %14.1f %12.1f %14.2f %14.2f %14.2f %12.1f\n", km.first, km.second,
                1e3 * measuredOverApproximation(km.first, km.second), get("Pair/0/0" + a), get("Pair/1/0" + a),
                get("FullBody3Obstacles" + a + "/100/0") * 1e-3, get(t + "/0") * 1e-3, get(t + "/1") * 1e-3,
                get("SetConfiguration" + a));
  }
  std::printf("\nFull body (FK + pieces + all pairs with broad phase + gradients) vs 3 obstacles with 5-40 mm clearance, k = %d, m = %d, CPU us (DistanceOptions default cutoff %d mm; the tracker's %d mm)\n", K, M, def_cut, trk_cut);
  std::printf("%12s %14s %18s %14s\n", "cutoff_mm", "random_us", "tracking_warm_us", "narrow_pairs");
  for (int cut : cuts) {
    const std::string a = "FullBody3Obstacles/" + std::to_string(K) + "/" + std::to_string(M) + "/" + std::to_string(cut);
    std::printf("%12d %14.2f %18.2f %14.1f\n", cut, get(a + "/0") * 1e-3, get(a + "/1") * 1e-3,
                rec.narrow.count(a + "/0") ? rec.narrow[a + "/0"] : -1.0);
  }
  benchmark::Shutdown();
  return 0;
}
