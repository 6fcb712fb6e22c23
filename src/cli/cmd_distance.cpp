// cr_cli distance: signed distance of every (body piece, obstacle part) pair of a scene at one configuration, JSON.
#include <cmath>
#include <iostream>

#include "cli.h"
#include "continuum_avoidance/core/distance.h"
#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/core/kinematics.h"
#include "continuum_avoidance/core/obstacle.h"

namespace continuum_avoidance {
namespace cli {
namespace {

std::string pairJson(const PairDistance& p, const std::vector<Obstacle>& obstacles, int pieces_per_segment) {
  const Obstacle& o = obstacles[p.obstacle];
  std::string s = "{\"segment\": " + std::to_string(p.segment) + ", \"piece\": " +
                  std::to_string(p.piece - p.segment * pieces_per_segment) + ", \"obstacle\": " + str(o.name);
  if (o.composite) s += ", \"part\": " + std::to_string(p.part);
  s += ", \"distance\": " + num(p.distance) + ", \"point_on_body\": " + vec(p.point_on_body) +
       ", \"point_on_obstacle\": " + vec(p.point_on_obstacle) + ", \"normal\": " + vec(p.normal) +
       ", \"culled\": " + (p.culled ? "true" : "false") + ", \"trusted\": " + (p.trusted ? "true" : "false") + "}";
  return s;
}

int runDistance(const Args& args) {
  args.allowOnly({"robot", "scene", "q", "t", "pieces", "cutoff"});
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  const RobotModel model = RobotModel::fromYamlFile(args.get("robot", packageDir() + "/config/robot.yaml"));
  const std::string scene_file = args.required("scene");
  const Eigen::VectorXd q = parseConfiguration(args, model);
  const double t = args.getDouble("t", 0.0);
  DistanceOptions opt;
  if (args.has("pieces")) {
    const double k = args.getDouble("pieces", 0.0);
    if (k != std::floor(k)) throw UsageError("--pieces must be an integer (got " + num(k) + ")");
    opt.pieces_per_segment = static_cast<int>(k);
  }
  opt.broad_phase_cutoff = args.getDouble("cutoff", 1e9);  // report every pair exactly unless asked
  const Scene scene = loadSceneFile(scene_file);
  for (const auto& r : scene.rejected) std::cerr << scene_file << ": rejected obstacle: " << r << "\n";
  if (!scene.rejected.empty()) throw ConfigError(scene_file, scene.rejected);

  KinematicsData data(model);
  forwardKinematics(model, data, q, true);
  DistanceEvaluator ev(model, opt);
  ev.setConfiguration(model, data);
  DistanceResult res;
  ev.allPairs(model, data, scene.obstacles, t, false, Chart::ThetaPhi, res);

  std::ostream& o = std::cout;
  o << "{\n  \"t\": " << num(t) << ",\n  \"pairs\": [";
  for (size_t i = 0; i < res.pairs.size(); ++i)
    o << (i ? ",\n    " : "\n    ") << pairJson(res.pairs[i], scene.obstacles, opt.pieces_per_segment);
  o << "\n  ],\n  \"min_distance\": " << (res.min_pair >= 0 ? num(res.min_distance) : "null")
    << ",\n  \"min_pair\": "
    << (res.min_pair >= 0 ? pairJson(res.pairs[res.min_pair], scene.obstacles, opt.pieces_per_segment) : "null")
    << "\n}\n";
  return 0;
}

const Registrar reg({"distance",
                     "distance [--robot FILE] --scene FILE --q \"theta1 phi1 theta2 phi2 ...\" [--t SECONDS] "
                     "[--pieces K] [--cutoff METRES]",
                     "signed distance [m] of every (body piece, obstacle part) pair at time t [s] (moving obstacles), "
                     "with witness points and normals (body toward obstacle), and the minimum; angles in rad. "
                     "--cutoff enables the broad phase (culled pairs report a lower bound)",
                     runDistance, {}});

}  // namespace
}  // namespace cli
}  // namespace continuum_avoidance
