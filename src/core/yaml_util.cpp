#include "continuum_avoidance/core/yaml_util.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>

#include "continuum_avoidance/core/robot_model.h"

namespace continuum_avoidance {
namespace yaml_util {

YAML::Node loadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, {"cannot open file"});
  std::stringstream ss;
  ss << in.rdbuf();
  return loadString(ss.str(), path);
}

YAML::Node loadString(const std::string& text, const std::string& source) {
  try {
    YAML::Node n = YAML::Load(text);
    if (!n.IsDefined() || n.IsNull()) throw ConfigError(source, {"file is empty"});
    if (!n.IsMap()) throw ConfigError(source, {"top level must be a map of keys"});
    return n;
  } catch (const YAML::Exception& e) {
    throw ConfigError(source, {std::string("YAML syntax error: ") + e.what()});
  }
}

std::string join(const std::string& parent, const std::string& key) {
  if (parent.empty()) return key;
  if (key.empty()) return parent;
  return parent + "." + key;
}

namespace {
/// Fetches node[key] or records "missing"; returns an undefined node when absent.
YAML::Node child(const YAML::Node& node, const std::string& key, const std::string& path, ProblemList& problems,
                 bool required) {
  if (!node || !node.IsMap()) {
    if (required) problems.add(path.empty() ? key : path, "expected a map containing '" + key + "'");
    return YAML::Node(YAML::NodeType::Undefined);
  }
  YAML::Node c = node[key];
  if (!c.IsDefined() || c.IsNull()) {
    if (required) problems.add(join(path, key), "missing");
    return YAML::Node(YAML::NodeType::Undefined);
  }
  return c;
}

std::optional<double> scalarToDouble(const YAML::Node& n, const std::string& full, ProblemList& problems) {
  if (!n.IsScalar()) {
    problems.add(full, "must be a number");
    return std::nullopt;
  }
  double v;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    problems.add(full, "must be a number (got '" + n.Scalar() + "')");
    return std::nullopt;
  }
  if (!std::isfinite(v)) {
    problems.add(full, "must be finite (got '" + n.Scalar() + "')");
    return std::nullopt;
  }
  return v;
}
}  // namespace

std::optional<double> getDouble(const YAML::Node& node, const std::string& key, const std::string& path,
                                ProblemList& problems, bool required) {
  YAML::Node c = child(node, key, path, problems, required);
  if (!c.IsDefined()) return std::nullopt;
  return scalarToDouble(c, join(path, key), problems);
}

std::optional<long> getInt(const YAML::Node& node, const std::string& key, const std::string& path,
                           ProblemList& problems, bool required) {
  YAML::Node c = child(node, key, path, problems, required);
  if (!c.IsDefined()) return std::nullopt;
  const std::string full = join(path, key);
  if (!c.IsScalar()) {
    problems.add(full, "must be an integer");
    return std::nullopt;
  }
  try {
    return c.as<long>();
  } catch (const YAML::Exception&) {
    problems.add(full, "must be an integer (got '" + c.Scalar() + "')");
    return std::nullopt;
  }
}

std::optional<std::string> getString(const YAML::Node& node, const std::string& key, const std::string& path,
                                     ProblemList& problems, bool required) {
  YAML::Node c = child(node, key, path, problems, required);
  if (!c.IsDefined()) return std::nullopt;
  if (!c.IsScalar()) {
    problems.add(join(path, key), "must be a string");
    return std::nullopt;
  }
  return c.Scalar();
}

std::optional<bool> getBool(const YAML::Node& node, const std::string& key, const std::string& path,
                            ProblemList& problems, bool required) {
  YAML::Node c = child(node, key, path, problems, required);
  if (!c.IsDefined()) return std::nullopt;
  try {
    return c.as<bool>();
  } catch (const YAML::Exception&) {
    problems.add(join(path, key), "must be true or false (got '" + (c.IsScalar() ? c.Scalar() : "?") + "')");
    return std::nullopt;
  }
}

std::optional<std::vector<double>> getDoubleList(const YAML::Node& node, const std::string& key,
                                                 const std::string& path, ProblemList& problems, int expected_size,
                                                 bool required) {
  YAML::Node c = child(node, key, path, problems, required);
  if (!c.IsDefined()) return std::nullopt;
  const std::string full = join(path, key);
  if (!c.IsSequence()) {
    problems.add(full, "must be a list of numbers");
    return std::nullopt;
  }
  if (expected_size >= 0 && static_cast<int>(c.size()) != expected_size) {
    problems.add(full, "must have " + std::to_string(expected_size) + " elements (got " + std::to_string(c.size()) + ")");
    return std::nullopt;
  }
  std::vector<double> out;
  out.reserve(c.size());
  bool ok = true;
  for (size_t i = 0; i < c.size(); ++i) {
    auto v = scalarToDouble(c[i], full + "[" + std::to_string(i) + "]", problems);
    if (!v) ok = false; else out.push_back(*v);
  }
  if (!ok) return std::nullopt;
  return out;
}

std::optional<Eigen::Vector3d> getVector3(const YAML::Node& node, const std::string& key, const std::string& path,
                                          ProblemList& problems, bool required) {
  auto v = getDoubleList(node, key, path, problems, 3, required);
  if (!v) return std::nullopt;
  return Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]);
}

std::optional<Eigen::Matrix3d> getOrientation(const YAML::Node& node, const std::string& path, ProblemList& problems) {
  const bool has_rpy = node && node.IsMap() && node["rpy"].IsDefined() && !node["rpy"].IsNull();
  const bool has_q = node && node.IsMap() && node["quaternion"].IsDefined() && !node["quaternion"].IsNull();
  if (has_rpy && has_q) {
    problems.add(path, "give either 'rpy' or 'quaternion', not both");
    return std::nullopt;
  }
  if (has_rpy) {
    auto v = getDoubleList(node, "rpy", path, problems, 3);
    if (!v) return std::nullopt;
    return rpyToMatrix((*v)[0], (*v)[1], (*v)[2]);
  }
  if (has_q) {
    auto v = getDoubleList(node, "quaternion", path, problems, 4);
    if (!v) return std::nullopt;
    Eigen::Quaterniond q((*v)[3], (*v)[0], (*v)[1], (*v)[2]);
    const double norm = q.norm();
    if (std::abs(norm - 1.0) > 1e-3) {
      problems.add(join(path, "quaternion"), "must be a unit quaternion [x, y, z, w] (norm " + std::to_string(norm) + ")");
      return std::nullopt;
    }
    return q.normalized().toRotationMatrix();
  }
  return Eigen::Matrix3d::Identity();
}

void checkKnownKeys(const YAML::Node& node, const std::vector<std::string>& known, const std::string& path,
                    ProblemList& problems) {
  if (!node || !node.IsMap()) return;
  for (const auto& kv : node) {
    const std::string k = kv.first.as<std::string>();
    bool found = false;
    for (const auto& kn : known) found = found || (kn == k);
    if (!found) problems.add(join(path, k), "unknown key");
  }
}

}  // namespace yaml_util
}  // namespace continuum_avoidance
