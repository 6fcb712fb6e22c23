#pragma once
/// \file yaml_util.h
/// \brief Checked reading of YAML values: every problem is recorded with its full key path,
/// nothing is defaulted silently, non-finite numbers are rejected.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "continuum_avoidance/core/errors.h"

namespace continuum_avoidance {
namespace yaml_util {

/// \brief Loads a YAML file; a missing or unparsable file throws ConfigError naming it.
YAML::Node loadFile(const std::string& path);

/// \brief Parses YAML text; `source` names it in errors.
YAML::Node loadString(const std::string& text, const std::string& source);

/// \brief Joins a parent key path and a child key: ("segments[1]", "length") -> "segments[1].length".
std::string join(const std::string& parent, const std::string& key);

/// \brief Reads a finite double at node[key]; records "missing" or "not a number" and returns nullopt.
std::optional<double> getDouble(const YAML::Node& node, const std::string& key, const std::string& path,
                                ProblemList& problems, bool required = true);

/// \brief Reads an integer at node[key].
std::optional<long> getInt(const YAML::Node& node, const std::string& key, const std::string& path,
                           ProblemList& problems, bool required = true);

/// \brief Reads a string at node[key].
std::optional<std::string> getString(const YAML::Node& node, const std::string& key, const std::string& path,
                                     ProblemList& problems, bool required = true);

/// \brief Reads a boolean at node[key].
std::optional<bool> getBool(const YAML::Node& node, const std::string& key, const std::string& path,
                            ProblemList& problems, bool required = true);

/// \brief Reads a sequence of finite doubles; `expected_size` < 0 accepts any length.
std::optional<std::vector<double>> getDoubleList(const YAML::Node& node, const std::string& key,
                                                 const std::string& path, ProblemList& problems,
                                                 int expected_size = -1, bool required = true);

/// \brief Reads a 3-vector [x, y, z].
std::optional<Eigen::Vector3d> getVector3(const YAML::Node& node, const std::string& key, const std::string& path,
                                          ProblemList& problems, bool required = true);

/// \brief Reads an orientation from node: `rpy: [roll, pitch, yaw]` [rad] or `quaternion: [x, y, z, w]`
/// (unit within 1e-3, renormalised), not both. Neither present: identity. Problems are recorded under `path`.
std::optional<Eigen::Matrix3d> getOrientation(const YAML::Node& node, const std::string& path, ProblemList& problems);

/// \brief Records a problem for every key of the map `node` that is not in `known` (catches typos such as
/// "lenght" that would otherwise leave a value at a default).
void checkKnownKeys(const YAML::Node& node, const std::vector<std::string>& known, const std::string& path,
                    ProblemList& problems);

}  // namespace yaml_util
}  // namespace continuum_avoidance
