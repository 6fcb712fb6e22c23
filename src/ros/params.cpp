#include "continuum_avoidance/ros/params.h"

#include <yaml-cpp/yaml.h>

#include <cstdio>

#include <ros/ros.h>

#include "continuum_avoidance/core/scenario.h"
#include "continuum_avoidance/ros/conversions.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace continuum_avoidance {

namespace {
std::string fmt(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}
}  // namespace

ParamReader::ParamReader(const XmlRpc::XmlRpcValue& params, const std::string& ns) : params_(params), ns_(ns) {
  if (!ns_.empty() && ns_.back() != '/') ns_ += '/';
}

XmlRpc::XmlRpcValue ParamReader::fetch(const ros::NodeHandle& pnh) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(pnh.getNamespace(), v) || v.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
    XmlRpc::XmlRpcValue empty;
    empty.begin();  // turns it into an empty struct
    return empty;
  }
  return v;
}

const XmlRpc::XmlRpcValue* ParamReader::find(const std::string& key) const {
  if (params_.getType() != XmlRpc::XmlRpcValue::TypeStruct) return nullptr;
  XmlRpc::XmlRpcValue& p = const_cast<XmlRpc::XmlRpcValue&>(params_);
  if (!p.hasMember(key)) return nullptr;
  return &p[key];
}

bool ParamReader::has(const std::string& key) const { return find(key) != nullptr; }

void ParamReader::add(const std::string& key, const std::string& problem) { problems_.add(ns_ + key, problem); }

bool ParamReader::readNumber(const std::string& key, double& out, double min, double max, bool min_open,
                             bool max_open) {
  const XmlRpc::XmlRpcValue* v = find(key);
  double x = 0.0;
  XmlRpc::XmlRpcValue& vv = const_cast<XmlRpc::XmlRpcValue&>(*v);
  if (v->getType() == XmlRpc::XmlRpcValue::TypeDouble) {
    x = static_cast<double>(vv);
  } else if (v->getType() == XmlRpc::XmlRpcValue::TypeInt) {
    x = static_cast<int>(vv);
  } else if (v->getType() == XmlRpc::XmlRpcValue::TypeString) {
    const std::string text = static_cast<std::string>(vv);
    char* end = nullptr;
    std::strtod(text.c_str(), &end);
    if (!text.empty() && end && *end == '\0')
      add(key, "must be a number (got the string '" + text + "': YAML 1.1 reads an exponent without a '.' as a "
               "string; write it as 1.0e-6)");
    else
      add(key, "must be a number (got the string '" + text + "')");
    return false;
  } else {
    add(key, "must be a number");
    return false;
  }
  if (!std::isfinite(x)) {
    add(key, "must be finite (got " + fmt(x) + ")");
    return false;
  }
  const bool below = min_open ? !(x > min) : !(x >= min);
  const bool above = max_open ? !(x < max) : !(x <= max);
  if (below || above) {
    std::string range;
    if (min > -1e299 && max < 1e299)
      range = std::string("in ") + (min_open ? "(" : "[") + fmt(min) + ", " + fmt(max) + (max_open ? ")" : "]");
    else if (min > -1e299)
      range = std::string(min_open ? "> " : ">= ") + fmt(min);
    else
      range = std::string(max_open ? "< " : "<= ") + fmt(max);
    add(key, "must be " + range + " (got " + fmt(x) + ")");
    return false;
  }
  out = x;
  return true;
}

bool ParamReader::number(const std::string& key, double& out, double min, double max, bool min_open, bool max_open) {
  if (!find(key)) {
    add(key, "missing (required)");
    return false;
  }
  return readNumber(key, out, min, max, min_open, max_open);
}

bool ParamReader::optionalNumber(const std::string& key, double& out, double min, double max, bool min_open,
                                 bool max_open) {
  if (!find(key)) return true;
  return readNumber(key, out, min, max, min_open, max_open);
}

bool ParamReader::optionalInteger(const std::string& key, int& out, int min, int max) {
  const XmlRpc::XmlRpcValue* v = find(key);
  if (!v) return true;
  if (v->getType() != XmlRpc::XmlRpcValue::TypeInt) {
    add(key, "must be an integer");
    return false;
  }
  const int x = static_cast<int>(const_cast<XmlRpc::XmlRpcValue&>(*v));
  if (x < min || x > max) {
    add(key, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "] (got " + std::to_string(x) + ")");
    return false;
  }
  out = x;
  return true;
}

bool ParamReader::integer(const std::string& key, int& out, int min, int max) {
  if (!find(key)) {
    add(key, "missing (required)");
    return false;
  }
  return optionalInteger(key, out, min, max);
}

bool ParamReader::optionalBoolean(const std::string& key, bool& out) {
  const XmlRpc::XmlRpcValue* v = find(key);
  if (!v) return true;
  if (v->getType() != XmlRpc::XmlRpcValue::TypeBoolean) {
    add(key, "must be true or false");
    return false;
  }
  out = static_cast<bool>(const_cast<XmlRpc::XmlRpcValue&>(*v));
  return true;
}

bool ParamReader::boolean(const std::string& key, bool& out) {
  if (!find(key)) {
    add(key, "missing (required)");
    return false;
  }
  return optionalBoolean(key, out);
}

bool ParamReader::optionalString(const std::string& key, std::string& out, bool allow_empty) {
  const XmlRpc::XmlRpcValue* v = find(key);
  if (!v) return true;
  if (v->getType() != XmlRpc::XmlRpcValue::TypeString) {
    add(key, "must be a string");
    return false;
  }
  const std::string s = static_cast<std::string>(const_cast<XmlRpc::XmlRpcValue&>(*v));
  if (s.empty() && !allow_empty) {
    add(key, "must not be empty");
    return false;
  }
  out = s;
  return true;
}

bool ParamReader::string(const std::string& key, std::string& out, bool allow_empty) {
  if (!find(key)) {
    add(key, "missing (required)");
    return false;
  }
  return optionalString(key, out, allow_empty);
}

bool ParamReader::numberList(const std::string& key, std::vector<double>& out, int expected_size) {
  const XmlRpc::XmlRpcValue* v = find(key);
  if (!v) {
    add(key, "missing (required)");
    return false;
  }
  if (v->getType() != XmlRpc::XmlRpcValue::TypeArray) {
    add(key, "must be a list of numbers");
    return false;
  }
  XmlRpc::XmlRpcValue& a = const_cast<XmlRpc::XmlRpcValue&>(*v);
  std::vector<double> r;
  for (int i = 0; i < a.size(); ++i) {
    double x;
    if (a[i].getType() == XmlRpc::XmlRpcValue::TypeDouble)
      x = static_cast<double>(a[i]);
    else if (a[i].getType() == XmlRpc::XmlRpcValue::TypeInt)
      x = static_cast<int>(a[i]);
    else {
      add(key + "[" + std::to_string(i) + "]", "must be a number");
      return false;
    }
    if (!std::isfinite(x)) {
      add(key + "[" + std::to_string(i) + "]", "must be finite");
      return false;
    }
    r.push_back(x);
  }
  if (expected_size >= 0 && static_cast<int>(r.size()) != expected_size) {
    add(key, "must have " + std::to_string(expected_size) + " numbers (got " + std::to_string(r.size()) + ")");
    return false;
  }
  out = r;
  return true;
}

void ParamReader::checkKnownKeys(const std::vector<std::string>& known) {
  if (params_.getType() != XmlRpc::XmlRpcValue::TypeStruct) return;
  for (auto it = params_.begin(); it != params_.end(); ++it) {
    bool found = false;
    for (const auto& k : known) found = found || (k == it->first);
    if (!found) add(it->first, "unknown parameter (a typo?)");
  }
}

std::string ParamReader::report() const {
  std::string s;
  for (const auto& p : problems_.items()) s += (s.empty() ? "" : "\n") + p;
  return s;
}

std::string packageDirectory() { return CA_PACKAGE_DIR; }

std::string resolveScenarioPath(const std::string& name) {
  if (name.find('/') != std::string::npos ||
      (name.size() > 5 && name.compare(name.size() - 5, 5, ".yaml") == 0))
    return name;
  return packageDirectory() + "/config/scenarios/" + name + ".yaml";
}

std::shared_ptr<const RobotModel> loadNodeRobot(const std::string& robot_file, const std::string& scenario_file) {
  if (!scenario_file.empty()) return loadScenarioFile(resolveScenarioPath(scenario_file)).robot;
  return std::make_shared<RobotModel>(RobotModel::fromYamlFile(robot_file));
}

void readRobotSource(ParamReader& r, std::string& scenario_file, std::string& robot_file,
                     std::vector<double>* initial_configuration) {
  r.optionalString("scenario_file", scenario_file, true);
  if (scenario_file.empty()) {
    r.string("robot_file", robot_file);
    if (initial_configuration) r.numberList("initial_configuration", *initial_configuration);
  } else {
    r.optionalString("robot_file", robot_file, true);
    if (initial_configuration && r.has("initial_configuration"))
      r.numberList("initial_configuration", *initial_configuration);
  }
}

bool loadSimulatorRobot(const std::string& node, const std::string& ns, const std::string& scenario_file,
                        const std::string& robot_file, const std::vector<double>& initial_configuration,
                        std::shared_ptr<const RobotModel>& model, Eigen::VectorXd& q) {
  Eigen::VectorXd q0;
  try {
    if (!scenario_file.empty()) {
      const Scenario s = loadScenarioFile(resolveScenarioPath(scenario_file));
      model = s.robot;
      q0 = s.initial_configuration;
    } else {
      model = loadNodeRobot(robot_file, "");
    }
  } catch (const std::exception& e) {
    ROS_FATAL("%s: %s", node.c_str(), e.what());
    return false;
  }
  if (!initial_configuration.empty())
    q0 = Eigen::Map<const Eigen::VectorXd>(initial_configuration.data(), initial_configuration.size());
  Configuration c;
  configurationToMsg(q0, c);
  std::string why = "needs " + std::to_string(model->numJoints()) + " numbers (theta, phi per segment)";
  if (q0.size() != model->numJoints() || !configurationFromMsg(*model, c, q, why)) {
    ROS_FATAL("%s: %s/initial_configuration: %s", node.c_str(), ns.c_str(), why.c_str());
    return false;
  }
  return true;
}

bool parametersValid(const ParamReader& r, const std::string& node) {
  if (r.ok()) return true;
  ROS_FATAL("%s: invalid parameters:\n%s", node.c_str(), r.report().c_str());
  return false;
}

YAML::Node xmlRpcToYaml(const XmlRpc::XmlRpcValue& in) {
  XmlRpc::XmlRpcValue& v = const_cast<XmlRpc::XmlRpcValue&>(in);  // XmlRpcValue's accessors are not const
  YAML::Node n;
  char buf[64];
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeStruct:
      n = YAML::Node(YAML::NodeType::Map);
      for (auto it = v.begin(); it != v.end(); ++it) n[it->first] = xmlRpcToYaml(it->second);
      break;
    case XmlRpc::XmlRpcValue::TypeArray:
      n = YAML::Node(YAML::NodeType::Sequence);
      for (int i = 0; i < v.size(); ++i) n.push_back(xmlRpcToYaml(v[i]));
      break;
    case XmlRpc::XmlRpcValue::TypeBoolean:
      n = static_cast<bool>(v) ? "true" : "false";
      break;
    case XmlRpc::XmlRpcValue::TypeInt:
      n = std::to_string(static_cast<int>(v));
      break;
    case XmlRpc::XmlRpcValue::TypeDouble:
      std::snprintf(buf, sizeof buf, "%.17g", static_cast<double>(v));
      n = std::string(buf);
      break;
    case XmlRpc::XmlRpcValue::TypeString:
      n = static_cast<std::string>(v);
      break;
    default:
      break;  // invalid / binary / date: a null node, reported by the loader as a bad value
  }
  return n;
}

}  // namespace continuum_avoidance
