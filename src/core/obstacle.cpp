#include "continuum_avoidance/core/obstacle.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/core/yaml_util.h"

namespace continuum_avoidance {
namespace {

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

/// Keys that carry shape data, and the ones each type uses.
const std::vector<std::string> kShapeKeys = {"radius", "size", "height", "vertices"};
std::vector<std::string> shapeKeysOf(ShapeType t) {
  switch (t) {
    case ShapeType::Sphere: return {"radius"};
    case ShapeType::Box: return {"size"};
    case ShapeType::Cylinder:
    case ShapeType::Capsule: return {"radius", "height"};
    case ShapeType::Convex: return {"vertices"};
  }
  return {};
}

bool parseShapeType(const std::string& s, ShapeType& t) {
  static const std::pair<const char*, ShapeType> names[] = {{"sphere", ShapeType::Sphere},
                                                            {"box", ShapeType::Box},
                                                            {"cylinder", ShapeType::Cylinder},
                                                            {"capsule", ShapeType::Capsule},
                                                            {"convex", ShapeType::Convex}};
  for (const auto& n : names)
    if (s == n.first) {
      t = n.second;
      return true;
    }
  return false;
}

/// Largest distance of a vertex from the plane through the first three "most spread" vertices; 0 if fewer than 4.
double polytopeThickness(const std::vector<Eigen::Vector3d>& v) {
  if (v.size() < 4) return 0.0;
  size_t i1 = 0;
  double best = -1.0;
  for (size_t i = 0; i < v.size(); ++i)
    if ((v[i] - v[0]).squaredNorm() > best) best = (v[i] - v[0]).squaredNorm(), i1 = i;
  const Eigen::Vector3d e = v[i1] - v[0];
  if (e.norm() <= 0.0) return 0.0;
  size_t i2 = 0;
  best = -1.0;
  for (size_t i = 0; i < v.size(); ++i) {
    const double d = e.cross(v[i] - v[0]).squaredNorm();
    if (d > best) best = d, i2 = i;
  }
  const Eigen::Vector3d n = e.cross(v[i2] - v[0]);
  if (n.norm() <= 0.0) return 0.0;
  const Eigen::Vector3d nu = n.normalized();
  double thick = 0.0;
  for (const auto& x : v) thick = std::max(thick, std::abs(nu.dot(x - v[0])));
  return thick;
}

void validateFrame(const Frame& f, const std::string& path, ProblemList& pr) {
  if (!f.p.allFinite()) pr.add(yaml_util::join(path, "position"), "must be finite");
  if (!f.R.allFinite() || (f.R.transpose() * f.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      f.R.determinant() <= 0.0)
    pr.add(yaml_util::join(path, "orientation"), "must be a finite rotation matrix");
}

void positive(double v, const std::string& key, ProblemList& pr) {
  if (!std::isfinite(v) || v <= 0.0) pr.add(key, "must be a finite number > 0 m (got " + fmt(v) + ")");
}

/// Shape checks of one part; `path` is the part's key path ("ball", "window.parts[2]").
void validatePart(const ConvexPart& p, const std::string& path, ProblemList& pr) {
  using yaml_util::join;
  switch (p.type) {
    case ShapeType::Sphere: positive(p.radius, join(path, "radius"), pr); break;
    case ShapeType::Box:
      for (int i = 0; i < 3; ++i) positive(p.size[i], join(path, "size[" + std::to_string(i) + "]"), pr);
      break;
    case ShapeType::Cylinder:
    case ShapeType::Capsule:
      positive(p.radius, join(path, "radius"), pr);
      positive(p.height, join(path, "height"), pr);
      break;
    case ShapeType::Convex: {
      bool finite = true;
      for (const auto& v : p.vertices) finite = finite && v.allFinite();
      if (!finite) {
        pr.add(join(path, "vertices"), "must be finite");
      } else if (p.vertices.size() < 4) {
        pr.add(join(path, "vertices"), "needs at least 4 non-coplanar vertices (got " +
                                           std::to_string(p.vertices.size()) + ")");
      } else if (polytopeThickness(p.vertices) <= 1e-9) {
        pr.add(join(path, "vertices"), "are coplanar (zero volume): need at least 4 non-coplanar vertices");
      }
      break;
    }
  }
  // A part carries only its own type's data ("unique part data").
  const auto used = shapeKeysOf(p.type);
  auto unused = [&](const char* key, bool set) {
    if (set && std::find(used.begin(), used.end(), key) == used.end())
      pr.add(join(path, key), std::string("not used by type '") + shapeTypeName(p.type) + "'");
  };
  unused("radius", p.radius != 0.0);
  unused("size", !p.size.isZero());
  unused("height", p.height != 0.0);
  unused("vertices", !p.vertices.empty());
  validateFrame(p.pose, path, pr);
  if (p.bounding_radius != 0.0 && !(p.bounding_radius >= computePartBoundingRadius(p) * (1.0 - 1e-12)))
    pr.add(join(path, "bounding_radius"), "smaller than the part's extent " + fmt(computePartBoundingRadius(p)) + " m");
}

void validateMotion(const MotionModel& m, const std::string& path, ProblemList& pr) {
  using yaml_util::join;
  switch (m.type) {
    case MotionModel::Type::None: break;
    case MotionModel::Type::Linear:
      if (!m.velocity.allFinite()) pr.add(join(path, "velocity"), "must be finite");
      break;
    case MotionModel::Type::Oscillate:
      if (!m.amplitude.allFinite()) pr.add(join(path, "amplitude"), "must be finite");
      if (!std::isfinite(m.frequency) || m.frequency <= 0.0)
        pr.add(join(path, "frequency"), "must be a finite number > 0 Hz (got " + fmt(m.frequency) + ")");
      if (!std::isfinite(m.phase)) pr.add(join(path, "phase"), "must be finite");
      break;
    case MotionModel::Type::Waypoints: {
      if (m.times.empty()) pr.add(join(path, "times"), "needs at least one waypoint");
      if (m.times.size() != m.positions.size())
        pr.add(join(path, "positions"), "needs one position per time (" + std::to_string(m.times.size()) +
                                            " times, " + std::to_string(m.positions.size()) + " positions)");
      for (size_t i = 0; i < m.times.size(); ++i) {
        if (!std::isfinite(m.times[i])) pr.add(join(path, "times[" + std::to_string(i) + "]"), "must be finite");
        if (i > 0 && !(m.times[i] > m.times[i - 1]))
          pr.add(join(path, "times[" + std::to_string(i) + "]"), "must be strictly increasing (" +
                                                                    fmt(m.times[i - 1]) + " then " + fmt(m.times[i]) + ")");
      }
      for (size_t i = 0; i < m.positions.size(); ++i)
        if (!m.positions[i].allFinite()) pr.add(join(path, "positions[" + std::to_string(i) + "]"), "must be finite");
      break;
    }
  }
}

std::vector<Eigen::Vector3d> parseVertices(const YAML::Node& node, const std::string& path, ProblemList& pr) {
  std::vector<Eigen::Vector3d> out;
  const YAML::Node v = node["vertices"];
  if (!v.IsDefined() || v.IsNull()) {
    pr.add(yaml_util::join(path, "vertices"), "missing");
    return out;
  }
  if (!v.IsSequence()) {
    pr.add(yaml_util::join(path, "vertices"), "must be a list of [x, y, z] points");
    return out;
  }
  for (size_t i = 0; i < v.size(); ++i) {
    const std::string key = "vertices[" + std::to_string(i) + "]";
    YAML::Node holder;
    holder[key] = v[i];
    if (auto p = yaml_util::getVector3(holder, key, path, pr, true)) out.push_back(*p);
  }
  return out;
}

/// Reads the shape data of `type` from `node` into `part`.
void parseShapeData(const YAML::Node& node, ShapeType type, const std::string& path, ConvexPart& part,
                    ProblemList& pr) {
  part.type = type;
  switch (type) {
    case ShapeType::Sphere:
      if (auto r = yaml_util::getDouble(node, "radius", path, pr)) part.radius = *r;
      break;
    case ShapeType::Box:
      if (auto s = yaml_util::getVector3(node, "size", path, pr)) part.size = *s;
      break;
    case ShapeType::Cylinder:
    case ShapeType::Capsule:
      if (auto r = yaml_util::getDouble(node, "radius", path, pr)) part.radius = *r;
      if (auto h = yaml_util::getDouble(node, "height", path, pr)) part.height = *h;
      break;
    case ShapeType::Convex:
      part.vertices = parseVertices(node, path, pr);
      break;
  }
  for (const auto& k : kShapeKeys) {
    const auto used = shapeKeysOf(type);
    if (node[k].IsDefined() && std::find(used.begin(), used.end(), k) == used.end())
      pr.add(yaml_util::join(path, k), std::string("not used by type '") + shapeTypeName(type) + "'");
  }
}

/// position (required unless `position_optional`) and rpy/quaternion (optional, identity) of `node`.
Frame parsePose(const YAML::Node& node, const std::string& path, ProblemList& pr, bool position_optional,
                bool* has_position = nullptr) {
  Frame f;
  const bool has = node["position"].IsDefined() && !node["position"].IsNull();
  if (has_position) *has_position = has;
  if (has || !position_optional)
    if (auto p = yaml_util::getVector3(node, "position", path, pr)) f.p = *p;
  if (auto R = yaml_util::getOrientation(node, path, pr)) f.R = *R;
  return f;
}

MotionModel parseMotion(const YAML::Node& node, const std::string& path, ProblemList& pr) {
  MotionModel m;
  if (!node.IsMap()) {
    pr.add(path, "must be a map with a 'type' (linear | oscillate | waypoints)");
    return m;
  }
  const auto type = yaml_util::getString(node, "type", path, pr);
  if (!type) return m;
  if (*type == "linear") {
    m.type = MotionModel::Type::Linear;
    yaml_util::checkKnownKeys(node, {"type", "velocity"}, path, pr);
    if (auto v = yaml_util::getVector3(node, "velocity", path, pr)) m.velocity = *v;
  } else if (*type == "oscillate") {
    m.type = MotionModel::Type::Oscillate;
    yaml_util::checkKnownKeys(node, {"type", "amplitude", "frequency", "phase"}, path, pr);
    if (auto a = yaml_util::getVector3(node, "amplitude", path, pr)) m.amplitude = *a;
    if (auto f = yaml_util::getDouble(node, "frequency", path, pr)) m.frequency = *f;
    if (auto ph = yaml_util::getDouble(node, "phase", path, pr, false)) m.phase = *ph;
  } else if (*type == "waypoints") {
    m.type = MotionModel::Type::Waypoints;
    yaml_util::checkKnownKeys(node, {"type", "times", "positions"}, path, pr);
    if (auto t = yaml_util::getDoubleList(node, "times", path, pr)) m.times = *t;
    const YAML::Node ps = node["positions"];
    if (!ps.IsDefined() || ps.IsNull()) {
      pr.add(yaml_util::join(path, "positions"), "missing");
    } else if (!ps.IsSequence()) {
      pr.add(yaml_util::join(path, "positions"), "must be a list of [x, y, z] positions");
    } else {
      for (size_t i = 0; i < ps.size(); ++i) {
        YAML::Node holder;
        holder["positions[" + std::to_string(i) + "]"] = ps[i];
        if (auto p = yaml_util::getVector3(holder, "positions[" + std::to_string(i) + "]", path, pr))
          m.positions.push_back(*p);
      }
    }
  } else {
    pr.add(yaml_util::join(path, "type"), "unknown motion type '" + *type + "' (linear | oscillate | waypoints)");
    return m;
  }
  validateMotion(m, path, pr);
  return m;
}

}  // namespace

const char* shapeTypeName(ShapeType t) {
  switch (t) {
    case ShapeType::Sphere: return "sphere";
    case ShapeType::Box: return "box";
    case ShapeType::Cylinder: return "cylinder";
    case ShapeType::Capsule: return "capsule";
    case ShapeType::Convex: return "convex";
  }
  return "?";
}

// ------------------------------------------------------------------------------------------------------------------
// Motion
// ------------------------------------------------------------------------------------------------------------------
Eigen::Vector3d MotionModel::positionAt(const Eigen::Vector3d& p0, double t) const {
  switch (type) {
    case Type::None: return p0;
    case Type::Linear: return p0 + velocity * t;
    case Type::Oscillate: return p0 + amplitude * std::sin(2.0 * M_PI * frequency * t + phase);
    case Type::Waypoints: {
      if (times.empty() || positions.size() != times.size()) return p0;
      if (t <= times.front()) return positions.front();
      if (t >= times.back()) return positions.back();
      const size_t i = static_cast<size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin());
      const double a = (t - times[i - 1]) / (times[i] - times[i - 1]);
      return positions[i - 1] + a * (positions[i] - positions[i - 1]);
    }
  }
  return p0;
}

Eigen::Vector3d MotionModel::velocityAt(double t) const {
  switch (type) {
    case Type::None: return Eigen::Vector3d::Zero();
    case Type::Linear: return velocity;
    case Type::Oscillate:
      return amplitude * (2.0 * M_PI * frequency * std::cos(2.0 * M_PI * frequency * t + phase));
    case Type::Waypoints: {
      if (times.size() < 2 || positions.size() != times.size() || t < times.front() || t >= times.back())
        return Eigen::Vector3d::Zero();
      const size_t i = static_cast<size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin());
      return (positions[i] - positions[i - 1]) / (times[i] - times[i - 1]);
    }
  }
  return Eigen::Vector3d::Zero();
}

double MotionModel::maxSpeed() const {
  switch (type) {
    case Type::None: return 0.0;
    case Type::Linear: return velocity.norm();
    case Type::Oscillate: return 2.0 * M_PI * std::abs(frequency) * amplitude.norm();
    case Type::Waypoints: {
      double v = 0.0;
      for (size_t i = 1; i < times.size() && i < positions.size(); ++i)
        v = std::max(v, (positions[i] - positions[i - 1]).norm() / (times[i] - times[i - 1]));
      return v;
    }
  }
  return 0.0;
}

// ------------------------------------------------------------------------------------------------------------------
// Obstacles and parts
// ------------------------------------------------------------------------------------------------------------------
Frame Obstacle::poseAt(double t) const {
  Frame f = pose;
  f.p = motion.positionAt(pose.p, t);
  return f;
}

double Obstacle::boundingRadius() const {
  double r = 0.0;
  for (const auto& p : parts)
    r = std::max(r, p.pose.p.norm() + (p.bounding_radius > 0.0 ? p.bounding_radius : computePartBoundingRadius(p)));
  return r;
}

double computePartBoundingRadius(const ConvexPart& p) {
  switch (p.type) {
    case ShapeType::Sphere: return p.radius;
    case ShapeType::Box: return 0.5 * p.size.norm();
    case ShapeType::Cylinder: return std::hypot(p.radius, 0.5 * p.height);
    case ShapeType::Capsule: return 0.5 * p.height + p.radius;
    case ShapeType::Convex: {
      double r = 0.0;
      for (const auto& v : p.vertices) r = std::max(r, v.norm());
      return r;
    }
  }
  return 0.0;
}

namespace {
ConvexPart finished(ConvexPart p) {
  p.bounding_radius = computePartBoundingRadius(p);
  return p;
}
}  // namespace

ConvexPart spherePart(double radius) {
  ConvexPart p;
  p.type = ShapeType::Sphere;
  p.radius = radius;
  return finished(p);
}
ConvexPart boxPart(const Eigen::Vector3d& size) {
  ConvexPart p;
  p.type = ShapeType::Box;
  p.size = size;
  return finished(p);
}
ConvexPart cylinderPart(double radius, double height) {
  ConvexPart p;
  p.type = ShapeType::Cylinder;
  p.radius = radius;
  p.height = height;
  return finished(p);
}
ConvexPart capsulePart(double radius, double height) {
  ConvexPart p;
  p.type = ShapeType::Capsule;
  p.radius = radius;
  p.height = height;
  return finished(p);
}
ConvexPart convexPart(const std::vector<Eigen::Vector3d>& vertices) {
  ConvexPart p;
  p.type = ShapeType::Convex;
  p.vertices = vertices;
  return finished(p);
}

Obstacle makeObstacle(const std::string& name, std::vector<ConvexPart> parts, const Frame& pose,
                      const MotionModel& motion) {
  Obstacle o;
  o.name = name;
  o.composite = parts.size() > 1;
  o.parts = std::move(parts);
  for (auto& p : o.parts) p.bounding_radius = computePartBoundingRadius(p);
  o.pose = pose;
  o.motion = motion;
  return o;
}

std::vector<std::string> validateObstacle(const Obstacle& o) {
  ProblemList pr;
  const std::string path = o.name.empty() ? "obstacle" : o.name;
  if (o.name.empty()) pr.add("name", "must not be empty");
  if (o.parts.empty()) pr.add(yaml_util::join(path, "parts"), "needs at least one convex part");
  if (!o.composite && o.parts.size() > 1)
    pr.add(yaml_util::join(path, "parts"), "a non-composite obstacle has exactly one part");
  for (size_t i = 0; i < o.parts.size(); ++i)
    validatePart(o.parts[i], o.composite ? yaml_util::join(path, "parts[" + std::to_string(i) + "]") : path, pr);
  validateFrame(o.pose, path, pr);
  validateMotion(o.motion, yaml_util::join(path, "motion"), pr);
  return pr.items();
}

// ------------------------------------------------------------------------------------------------------------------
// Parsing
// ------------------------------------------------------------------------------------------------------------------
Obstacle parseObstacle(const YAML::Node& node, int index, const std::string& source) {
  ProblemList pr;
  const std::string slot = "obstacles[" + std::to_string(index) + "]";
  if (!node.IsMap()) throw ConfigError(source, {slot + ": must be a map with 'name' and 'type'"});
  Obstacle o;
  std::string path = slot;
  if (auto name = yaml_util::getString(node, "name", slot, pr)) {
    if (name->empty())
      pr.add(yaml_util::join(slot, "name"), "must not be empty");
    else
      o.name = *name, path = *name;
  }
  const auto type = yaml_util::getString(node, "type", path, pr);
  if (!type) {
    pr.throwIfAny(source);
    return o;
  }
  const bool has_motion = node["motion"].IsDefined() && !node["motion"].IsNull();
  if (has_motion) o.motion = parseMotion(node["motion"], yaml_util::join(path, "motion"), pr);
  const bool waypoints = o.motion.type == MotionModel::Type::Waypoints;
  bool has_position = false;
  o.pose = parsePose(node, path, pr, waypoints, &has_position);
  if (waypoints && !has_position && !o.motion.positions.empty()) o.pose.p = o.motion.positions.front();

  ShapeType st;
  if (*type == "composite") {
    o.composite = true;
    yaml_util::checkKnownKeys(node, {"name", "type", "parts", "position", "rpy", "quaternion", "motion"}, path, pr);
    const YAML::Node parts = node["parts"];
    if (!parts.IsDefined() || parts.IsNull()) {
      pr.add(yaml_util::join(path, "parts"), "missing");
    } else if (!parts.IsSequence() || parts.size() == 0) {
      pr.add(yaml_util::join(path, "parts"), "must be a non-empty list of convex parts");
    } else {
      for (size_t i = 0; i < parts.size(); ++i) {
        const std::string ppath = yaml_util::join(path, "parts[" + std::to_string(i) + "]");
        const YAML::Node pn = parts[i];
        if (!pn.IsMap()) {
          pr.add(ppath, "must be a map with a 'type'");
          continue;
        }
        const auto ptype = yaml_util::getString(pn, "type", ppath, pr);
        if (!ptype) continue;
        if (!parseShapeType(*ptype, st)) {
          pr.add(yaml_util::join(ppath, "type"), "unknown part type '" + *ptype +
                                                     "' (sphere | box | cylinder | capsule | convex; parts cannot nest)");
          continue;
        }
        std::vector<std::string> known = {"type", "position", "rpy", "quaternion"};
        for (const auto& k : kShapeKeys) known.push_back(k);
        yaml_util::checkKnownKeys(pn, known, ppath, pr);
        ConvexPart part;
        parseShapeData(pn, st, ppath, part, pr);
        part.pose = parsePose(pn, ppath, pr, false);
        part.bounding_radius = computePartBoundingRadius(part);
        validatePart(part, ppath, pr);
        o.parts.push_back(part);
      }
    }
  } else if (parseShapeType(*type, st)) {
    std::vector<std::string> known = {"name", "type", "position", "rpy", "quaternion", "motion"};
    for (const auto& k : kShapeKeys) known.push_back(k);
    yaml_util::checkKnownKeys(node, known, path, pr);
    ConvexPart part;
    parseShapeData(node, st, path, part, pr);
    part.bounding_radius = computePartBoundingRadius(part);
    validatePart(part, path, pr);
    o.parts.push_back(part);
  } else {
    pr.add(yaml_util::join(path, "type"),
           "unknown obstacle type '" + *type + "' (sphere | box | cylinder | capsule | convex | composite)");
  }
  pr.throwIfAny(source);
  return o;
}

Scene parseScene(const YAML::Node& root, const std::string& source) {
  const YAML::Node list = root["obstacles"];
  if (!list.IsDefined()) throw ConfigError(source, {"obstacles: missing (give an empty list [] for no obstacles)"});
  if (!list.IsSequence()) throw ConfigError(source, {"obstacles: must be a list of obstacles"});
  Scene scene;
  std::set<std::string> names;
  for (size_t i = 0; i < list.size(); ++i) {
    try {
      Obstacle o = parseObstacle(list[i], static_cast<int>(i), source);
      if (!names.insert(o.name).second) {
        scene.rejected.push_back(o.name + ".name: duplicate obstacle name (obstacles[" + std::to_string(i) +
                                 "] rejected, the first one is kept)");
        continue;
      }
      scene.obstacles.push_back(std::move(o));
    } catch (const ConfigError& e) {
      std::string msg;
      for (const auto& p : e.problems()) msg += (msg.empty() ? "" : "; ") + p;
      scene.rejected.push_back(msg);
    }
  }
  return scene;
}

Scene loadSceneFile(const std::string& path) { return parseScene(yaml_util::loadFile(path), path); }

}  // namespace continuum_avoidance
