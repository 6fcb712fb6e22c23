#include "continuum_avoidance/core/scenario.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cmath>

#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/core/yaml_util.h"

namespace continuum_avoidance {
namespace {

std::string dirOf(const std::string& path) {
  const auto pos = path.find_last_of('/');
  return pos == std::string::npos ? std::string(".") : path.substr(0, pos);
}

/// Orthonormal basis (e1, e2) of the plane with normal n: e1 is world z projected onto the plane, or world x if n
/// is within about 25 deg of z. The curve starts at centre + radius * e1.
void planeBasis(const Eigen::Vector3d& n, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  const Eigen::Vector3d a = std::abs(n.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  e1 = (a - a.dot(n) * n).normalized();
  e2 = n.cross(e1);
}

/// Resamples a closed polyline to `count` points equally spaced along its length (constant tip speed).
std::vector<Eigen::Vector3d> resampleClosed(const std::vector<Eigen::Vector3d>& poly, int count) {
  std::vector<double> cum(poly.size() + 1, 0.0);
  for (size_t i = 0; i < poly.size(); ++i) cum[i + 1] = cum[i] + (poly[(i + 1) % poly.size()] - poly[i]).norm();
  const double total = cum.back();
  std::vector<Eigen::Vector3d> out;
  size_t seg = 0;
  for (int k = 0; k < count; ++k) {
    const double s = total * k / count;
    while (seg + 1 < cum.size() - 1 && cum[seg + 1] < s) ++seg;
    const double len = cum[seg + 1] - cum[seg];
    const double f = len > 0 ? (s - cum[seg]) / len : 0.0;
    out.push_back(poly[seg] + f * (poly[(seg + 1) % poly.size()] - poly[seg]));
  }
  return out;
}

struct TrajectoryReader {
  const YAML::Node& node;
  const std::string path = "trajectory";
  ProblemList& pr;

  Eigen::Vector3d vec3(const char* key, bool required = true, Eigen::Vector3d def = Eigen::Vector3d::Zero()) {
    auto v = yaml_util::getVector3(node, key, path, pr, required);
    return v ? *v : def;
  }
  double positive(const char* key) {
    auto v = yaml_util::getDouble(node, key, path, pr);
    if (v && *v <= 0) pr.add(yaml_util::join(path, key), "must be > 0 (got " + std::to_string(*v) + ")");
    return v ? *v : 1.0;
  }
  int count(const char* key, int min, bool required = true, int def = 1) {
    auto v = yaml_util::getInt(node, key, path, pr, required);
    if (!v) return def;
    if (*v < min) {
      pr.add(yaml_util::join(path, key), "must be >= " + std::to_string(min) + " (got " + std::to_string(*v) + ")");
      return def;
    }
    if (*v > 10000000) {
      pr.add(yaml_util::join(path, key), "is too large (got " + std::to_string(*v) + ")");
      return def;
    }
    return static_cast<int>(*v);
  }
  Eigen::Vector3d normal() {
    Eigen::Vector3d n = vec3("normal", false, Eigen::Vector3d::UnitZ());
    if (n.norm() < 1e-9) {
      pr.add(path + ".normal", "must be a non-zero vector");
      return Eigen::Vector3d::UnitZ();
    }
    return n.normalized();
  }
};

void parseTrajectory(const YAML::Node& tn, Scenario& sc, ProblemList& pr) {
  if (!tn.IsDefined() || tn.IsNull()) {
    pr.add("trajectory", "missing");
    return;
  }
  if (!tn.IsMap()) {
    pr.add("trajectory", "must be a map with a 'type'");
    return;
  }
  TrajectoryReader rd{tn, "trajectory", pr};
  auto type = yaml_util::getString(tn, "type", "trajectory", pr);
  if (!type) return;
  sc.trajectory_type = *type;
  if (*type == "circle") {
    yaml_util::checkKnownKeys(tn, {"type", "center", "radius", "normal", "points", "laps"}, "trajectory", pr);
    const Eigen::Vector3d c = rd.vec3("center");
    const double r = rd.positive("radius");
    const Eigen::Vector3d n = rd.normal();
    const int points = rd.count("points", 3);
    const int laps = rd.count("laps", 1, false, 1);
    Eigen::Vector3d e1, e2;
    planeBasis(n, e1, e2);
    for (int k = 0; k < points * laps; ++k) {
      const double a = 2.0 * M_PI * (k % points) / points;
      sc.targets.push_back(c + r * (std::cos(a) * e1 + std::sin(a) * e2));
    }
  } else if (*type == "heart") {
    yaml_util::checkKnownKeys(tn, {"type", "center", "size", "normal", "points", "laps"}, "trajectory", pr);
    const Eigen::Vector3d c = rd.vec3("center");
    const double width = rd.positive("size");
    const Eigen::Vector3d n = rd.normal();
    const int points = rd.count("points", 8);
    const int laps = rd.count("laps", 1, false, 1);
    Eigen::Vector3d e1, e2;
    planeBasis(n, e1, e2);
    // The classic heart curve x = 16 sin^3 s, y = 13 cos s - 5 cos 2s - 2 cos 3s - cos 4s (32 units wide), its
    // bounding box centred on `center`, its top toward e1, resampled to equal spacing.
    std::vector<Eigen::Vector2d> raw;
    double ymin = 1e9, ymax = -1e9;
    for (int i = 0; i < 4000; ++i) {
      const double s = 2.0 * M_PI * i / 4000;
      const double x = 16 * std::pow(std::sin(s), 3);
      const double y = 13 * std::cos(s) - 5 * std::cos(2 * s) - 2 * std::cos(3 * s) - std::cos(4 * s);
      raw.emplace_back(x, y);
      ymin = std::min(ymin, y);
      ymax = std::max(ymax, y);
    }
    const double scale = width / 32.0, yc = 0.5 * (ymin + ymax);
    std::vector<Eigen::Vector3d> poly;
    for (const auto& p : raw) poly.push_back(c + scale * (p.x() * e2 + (p.y() - yc) * e1));
    const auto lap = resampleClosed(poly, points);
    for (int l = 0; l < laps; ++l) sc.targets.insert(sc.targets.end(), lap.begin(), lap.end());
  } else if (*type == "waypoints") {
    yaml_util::checkKnownKeys(tn, {"type", "waypoints", "points_per_segment"}, "trajectory", pr);
    const int per = rd.count("points_per_segment", 1);
    const YAML::Node w = tn["waypoints"];
    if (!w.IsDefined() || !w.IsSequence() || w.size() < 2) {
      pr.add("trajectory.waypoints", "must be a list of at least two [x, y, z] points");
      return;
    }
    std::vector<Eigen::Vector3d> pts;
    for (size_t i = 0; i < w.size(); ++i) {
      YAML::Node holder;
      holder["p"] = w[i];
      auto p = yaml_util::getVector3(holder, "p", "", pr);
      if (!p) {
        pr.add("trajectory.waypoints[" + std::to_string(i) + "]", "must be [x, y, z] (finite numbers)");
        return;
      }
      pts.push_back(*p);
    }
    for (size_t i = 0; i + 1 < pts.size(); ++i)
      for (int k = 0; k < per; ++k) sc.targets.push_back(pts[i] + (pts[i + 1] - pts[i]) * (double(k) / per));
    sc.targets.push_back(pts.back());
  } else if (*type == "region") {
    yaml_util::checkKnownKeys(tn, {"type", "center", "size", "steps"}, "trajectory", pr);
    Region reg;
    reg.center = rd.vec3("center");
    reg.size = rd.vec3("size");
    if ((reg.size.array() <= 0).any()) pr.add("trajectory.size", "every edge must be > 0 m");
    const int steps = rd.count("steps", 1);
    sc.regions.assign(steps, reg);
  } else {
    pr.add("trajectory.type", "unknown type '" + *type + "' (expected circle, heart, waypoints or region)");
  }
}

}  // namespace

Scenario loadScenarioFile(const std::string& path) {
  const YAML::Node root = yaml_util::loadFile(path);
  ProblemList pr;
  yaml_util::checkKnownKeys(root,
                            {"name", "description", "notes", "robot", "robot_base", "dt", "safety_margin", "limits", "tracker",
                             "initial_configuration", "trajectory", "obstacles", "duration"},
                            "", pr);
  Scenario sc;
  sc.source = path;
  sc.name = yaml_util::getString(root, "name", "", pr).value_or("");

  // Robot: relative to this file, default the package's config/robot.yaml.
  std::string robot = std::string(CA_PACKAGE_DIR) + "/config/robot.yaml";
  if (auto r = yaml_util::getString(root, "robot", "", pr, false)) robot = (*r)[0] == '/' ? *r : dirOf(path) + "/" + *r;
  sc.robot_file = robot;
  try {
    RobotModel model = RobotModel::fromYamlFile(robot);
    // robot_base: where this scenario mounts the robot (overrides the robot file's base pose).
    const YAML::Node rb = root["robot_base"];
    if (rb.IsDefined() && !rb.IsNull()) {
      yaml_util::checkKnownKeys(rb, {"position", "rpy", "quaternion"}, "robot_base", pr);
      Frame base = model.base();
      if (auto p = yaml_util::getVector3(rb, "position", "robot_base", pr)) base.p = *p;
      if (auto R = yaml_util::getOrientation(rb, "robot_base", pr)) base.R = *R;
      model = RobotModel(model.segments(), base, path);
    }
    sc.robot = std::make_shared<const RobotModel>(std::move(model));
  } catch (const ConfigError& e) {
    for (const auto& p : e.problems()) pr.add("robot", robot + ": " + p);
  }

  TrackerOptions& to = sc.tracker;
  if (auto v = yaml_util::getDouble(root, "dt", "", pr)) {
    if (*v <= 0 || *v > 1.0) pr.add("dt", "must be in (0, 1] s (got " + std::to_string(*v) + ")");
    to.dt = *v;
  }
  if (auto v = yaml_util::getDouble(root, "safety_margin", "", pr)) {
    if (*v < 0) pr.add("safety_margin", "must be >= 0 m (got " + std::to_string(*v) + ")");
    to.safety_margin = *v;
  }
  const YAML::Node lim = root["limits"];
  if (lim.IsDefined() && !lim.IsNull()) {
    yaml_util::checkKnownKeys(lim, {"max_step", "max_tip_speed", "tendon_stroke"}, "limits", pr);
    if (auto v = yaml_util::getDouble(lim, "max_step", "limits", pr, false)) {
      if (*v <= 0) pr.add("limits.max_step", "must be > 0 rad");
      to.max_step = *v;
    }
    if (auto v = yaml_util::getDouble(lim, "max_tip_speed", "limits", pr, false)) {
      if (*v <= 0) pr.add("limits.max_tip_speed", "must be > 0 m/s");
      to.max_tip_speed = *v;
    }
    if (auto v = yaml_util::getDouble(lim, "tendon_stroke", "limits", pr, false)) {
      if (*v < 0) pr.add("limits.tendon_stroke", "must be >= 0 m (0 disables it)");
      to.tendon_stroke = *v;
    }
  }
  const YAML::Node tr = root["tracker"];
  if (tr.IsDefined() && !tr.IsNull()) {
    yaml_util::checkKnownKeys(tr,
                              {"tracking_tolerance", "regularization", "max_evaluations", "max_time",
                               "pieces_per_segment", "candidate_cutoff"},
                              "tracker", pr);
    if (auto v = yaml_util::getDouble(tr, "tracking_tolerance", "tracker", pr, false)) to.tracking_tolerance = *v;
    if (auto v = yaml_util::getDouble(tr, "regularization", "tracker", pr, false)) to.regularization = *v;
    if (auto v = yaml_util::getInt(tr, "max_evaluations", "tracker", pr, false)) to.max_evaluations = static_cast<int>(*v);
    if (auto v = yaml_util::getDouble(tr, "max_time", "tracker", pr, false)) to.max_time = *v;
    if (auto v = yaml_util::getInt(tr, "pieces_per_segment", "tracker", pr, false))
      to.distance.pieces_per_segment = static_cast<int>(*v);
    if (auto v = yaml_util::getDouble(tr, "candidate_cutoff", "tracker", pr, false)) to.candidate_cutoff = *v;
  }
  try {
    to.validate();
  } catch (const std::invalid_argument& e) {
    pr.add("tracker options", e.what());
  }

  if (sc.robot) {
    const int nj = sc.robot->numJoints();
    if (auto q = yaml_util::getDoubleList(root, "initial_configuration", "", pr, nj, false)) {
      sc.initial_configuration = Eigen::Map<const Eigen::VectorXd>(q->data(), nj);
      for (int k = 0; k < sc.robot->numSegments(); ++k) {
        const double th = sc.initial_configuration[2 * k];
        if (th < 0 || th > sc.robot->segment(k).theta_max)
          pr.add("initial_configuration[" + std::to_string(2 * k) + "]",
                 "theta_" + std::to_string(k + 1) + " must be in [0, theta_max] rad (got " + std::to_string(th) + ")");
      }
    } else {
      sc.initial_configuration = Eigen::VectorXd::Zero(nj);
    }
  }

  parseTrajectory(root["trajectory"], sc, pr);

  if (!root["obstacles"].IsDefined()) {
    pr.add("obstacles", "missing (use 'obstacles: []' for none)");
  } else {
    try {
      sc.scene = parseScene(root, path);
      for (const auto& rej : sc.scene.rejected) pr.add("obstacles", rej);
    } catch (const ConfigError& e) {
      for (const auto& p : e.problems()) pr.add("obstacles", p);
    }
  }
  pr.throwIfAny(path);
  return sc;
}

}  // namespace continuum_avoidance
