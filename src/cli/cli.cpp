#include "cli.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "continuum_avoidance/core/errors.h"

namespace continuum_avoidance {
namespace cli {

Args::Args(int argc, char** argv, int first, const std::vector<std::string>& flags) {
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) == 0 && a.size() > 2) {
      std::string key = a.substr(2), value;
      const auto eq = key.find('=');
      bool is_flag = false;
      for (const auto& f : flags) is_flag = is_flag || f == key;
      if (eq != std::string::npos) {
        value = key.substr(eq + 1);
        key = key.substr(0, eq);
      } else if (!is_flag) {
        if (i + 1 >= argc) throw UsageError("option --" + key + " needs a value");
        value = argv[++i];
      }
      if (opts_.count(key)) throw UsageError("option --" + key + " given twice");
      opts_[key] = value;
    } else {
      pos_.push_back(a);
    }
  }
}

std::string Args::required(const std::string& key) const {
  auto it = opts_.find(key);
  if (it == opts_.end()) throw UsageError("missing required option --" + key);
  return it->second;
}

std::string Args::get(const std::string& key, const std::string& def) const {
  auto it = opts_.find(key);
  return it == opts_.end() ? def : it->second;
}

double Args::getDouble(const std::string& key, double def) const {
  auto it = opts_.find(key);
  if (it == opts_.end()) return def;
  const Eigen::VectorXd v = parseVector(it->second, "--" + key);
  if (v.size() != 1) throw UsageError("--" + key + " must be one number (got '" + it->second + "')");
  return v[0];
}

void Args::allowOnly(const std::vector<std::string>& known) const {
  for (const auto& kv : opts_) {
    bool ok = false;
    for (const auto& k : known) ok = ok || k == kv.first;
    if (!ok) throw UsageError("unknown option --" + kv.first);
  }
}

Eigen::VectorXd parseConfiguration(const Args& args, const RobotModel& model) {
  const Eigen::VectorXd q = parseVector(args.required("q"), "--q");
  if (q.size() != model.numJoints())
    throw UsageError("--q needs " + std::to_string(model.numJoints()) + " numbers (theta, phi per segment for " +
                     std::to_string(model.numSegments()) + " segments), got " + std::to_string(q.size()));
  for (int k = 0; k < model.numSegments(); ++k) {
    const double th = q[2 * k];
    if (th < 0.0 || th > model.segment(k).theta_max)
      throw UsageError("--q: theta_" + std::to_string(k + 1) + " = " + num(th) + " rad is outside [0, theta_max = " +
                       num(model.segment(k).theta_max) + "]");
  }
  return q;
}

Eigen::VectorXd parseVector(const std::string& text, const std::string& what) {
  std::string t = text;
  for (char& c : t)
    if (c == ',' || c == '[' || c == ']') c = ' ';
  std::istringstream in(t);
  std::vector<double> vals;
  std::string tok;
  while (in >> tok) {
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0') throw UsageError(what + ": '" + tok + "' is not a number");
    if (!std::isfinite(v)) throw UsageError(what + ": '" + tok + "' is not finite");
    vals.push_back(v);
  }
  if (vals.empty()) throw UsageError(what + ": no numbers given");
  return Eigen::Map<Eigen::VectorXd>(vals.data(), static_cast<Eigen::Index>(vals.size()));
}

std::map<std::string, Command>& registry() {
  static std::map<std::string, Command> r;
  return r;
}

Registrar::Registrar(Command c) { registry()[c.name] = std::move(c); }

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.12g", v);
  return buf;
}

std::string vec(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

std::string mat(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) s += (i ? ", " : "") + vec(m.row(i).transpose());
  return s + "]";
}

std::string str(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (c == '\n') o += "\\n";
    else if (static_cast<unsigned char>(c) < 0x20) { char b[8]; std::snprintf(b, sizeof b, "\\u%04x", c); o += b; }
    else o += c;
  }
  return o + "\"";
}

std::string packageDir() { return CA_PACKAGE_DIR; }

}  // namespace cli
}  // namespace continuum_avoidance

int main(int argc, char** argv) {
  using namespace continuum_avoidance::cli;
  auto usage = [](std::ostream& os) {
    os << "usage: cr_cli COMMAND [options]\n\ncommands:\n";
    for (const auto& kv : registry()) os << "  " << kv.second.usage << "\n      " << kv.second.summary << "\n";
  };
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  auto it = registry().find(argv[1]);
  if (it == registry().end()) {
    std::cerr << "cr_cli: unknown command '" << argv[1] << "'\n";
    usage(std::cerr);
    return 2;
  }
  try {
    Args args(argc, argv, 2, it->second.flags);
    return it->second.run(args);
  } catch (const UsageError& e) {
    std::cerr << "cr_cli " << it->first << ": " << e.what() << "\nusage: " << it->second.usage << "\n";
    return 2;
  } catch (const continuum_avoidance::ConfigError& e) {
    std::cerr << "cr_cli " << it->first << ": invalid input:\n" << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "cr_cli " << it->first << ": error: " << e.what() << "\n";
    return 1;
  }
}
