#pragma once
/// \file params.h
/// \brief Checked reading of a node's private parameters: every missing or invalid key is collected, named, and
/// reported at once; init() then returns false and main() exits non-zero. No silent default for a safety value:
/// required keys have no default; optional keys take the documented default of config/*.yaml.

#include <xmlrpcpp/XmlRpcValue.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "continuum_avoidance/core/errors.h"
#include "continuum_avoidance/core/robot_model.h"

namespace ros {
class NodeHandle;
}
namespace YAML {
class Node;
}

namespace continuum_avoidance {

/// \brief Reads typed values from a struct of parameters (a node's private namespace as one XmlRpc struct).
///
/// Keys are reported as `ns + key` (for example `/tracker_node/rate`). Integers are accepted where a double is
/// expected; non-finite numbers, wrong types and out-of-range values are problems.
class ParamReader {
 public:
  /// \brief `params` must be a struct (an empty or non-struct value means "no parameters at all").
  ParamReader(const XmlRpc::XmlRpcValue& params, const std::string& ns);

  /// \brief Fetches every private parameter of `pnh` (empty struct when there is none).
  static XmlRpc::XmlRpcValue fetch(const ros::NodeHandle& pnh);

  bool has(const std::string& key) const;

  /// \brief A required finite number in [min, max] (exclusive bounds with min_open / max_open).
  bool number(const std::string& key, double& out, double min = -1e300, double max = 1e300, bool min_open = false,
              bool max_open = false);
  /// \brief As number(), but an absent key leaves `out` unchanged (its documented default).
  bool optionalNumber(const std::string& key, double& out, double min = -1e300, double max = 1e300,
                      bool min_open = false, bool max_open = false);
  /// \brief A required integer in [min, max].
  bool integer(const std::string& key, int& out, int min, int max);
  bool optionalInteger(const std::string& key, int& out, int min, int max);
  /// \brief A required boolean.
  bool boolean(const std::string& key, bool& out);
  bool optionalBoolean(const std::string& key, bool& out);
  /// \brief A required string (non-empty unless allow_empty).
  bool string(const std::string& key, std::string& out, bool allow_empty = false);
  bool optionalString(const std::string& key, std::string& out, bool allow_empty = false);
  /// \brief A required list of finite numbers; size checked if expected_size >= 0.
  bool numberList(const std::string& key, std::vector<double>& out, int expected_size = -1);

  /// \brief Records a problem for `key` (relations between keys: "max_time: must be < 1/rate = 0.01 s").
  void add(const std::string& key, const std::string& problem);
  /// \brief Records a problem for every key not in `known` (typos would otherwise leave a default in place).
  void checkKnownKeys(const std::vector<std::string>& known);

  bool ok() const { return problems_.empty(); }
  /// \brief The problems as "ns/key: problem" strings.
  const std::vector<std::string>& problems() const { return problems_.items(); }
  /// \brief All problems, one per line, for the start-up error message.
  std::string report() const;

 private:
  const XmlRpc::XmlRpcValue* find(const std::string& key) const;
  bool readNumber(const std::string& key, double& out, double min, double max, bool min_open, bool max_open);
  XmlRpc::XmlRpcValue params_;
  std::string ns_;
  ProblemList problems_;
};

/// \brief A parameter tree as a YAML node (structs -> maps, arrays -> sequences, scalars -> scalars), so that a
/// core options loader (e.g. MotorDriverOptions::fromYaml) validates a node's parameters with its own messages.
YAML::Node xmlRpcToYaml(const XmlRpc::XmlRpcValue& v);

/// \brief Resolves a scenario name ("sim1_sphere") to config/scenarios/NAME.yaml of the package; a value containing
/// '/' or ending in ".yaml" is returned unchanged (a path).
std::string resolveScenarioPath(const std::string& name_or_path);

/// \brief The package's source directory (config/, launch/, ...).
std::string packageDirectory();

/// \brief The robot of a node: from `scenario_file` (its robot, including its robot_base) if that is non-empty,
/// else from `robot_file`. Throws ConfigError naming the file, key and problem.
std::shared_ptr<const RobotModel> loadNodeRobot(const std::string& robot_file, const std::string& scenario_file);

/// \brief Reads where a node's robot comes from: `scenario_file` (optional, "" = none) and `robot_file`, required
/// without a scenario and optional with one (the scenario brings its robot). With `initial_configuration` non-null,
/// that list ([rad], theta/phi per segment) is likewise required without a scenario and optional with one.
void readRobotSource(ParamReader& r, std::string& scenario_file, std::string& robot_file,
                     std::vector<double>* initial_configuration = nullptr);

/// \brief True if `r` found no problem; otherwise logs every problem at once (ROS_FATAL "<node>: invalid
/// parameters:", one per line) and returns false, so that init() stops the node.
bool parametersValid(const ParamReader& r, const std::string& node);

/// \brief The robot and start configuration of a simulator node (robot_sim_node, robot_sim): the scenario's robot
/// and initial configuration, or `robot_file`'s robot; a non-empty `initial_configuration` [rad] replaces the
/// scenario's. The configuration must have theta/phi per segment within the limits. On a problem: logs it
/// (ROS_FATAL naming `node` and the file, or `ns`/initial_configuration) and returns false.
bool loadSimulatorRobot(const std::string& node, const std::string& ns, const std::string& scenario_file,
                        const std::string& robot_file, const std::vector<double>& initial_configuration,
                        std::shared_ptr<const RobotModel>& model, Eigen::VectorXd& q);

}  // namespace continuum_avoidance
