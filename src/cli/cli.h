#pragma once
/// \file cli.h
/// \brief The cr_cli framework: subcommand registry, argument parsing, JSON output. One .cpp per subcommand.

#include <Eigen/Core>
#include <functional>
#include <map>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "continuum_avoidance/core/robot_model.h"

namespace continuum_avoidance {
namespace cli {

/// \brief Bad command-line usage: printed with the command's usage line, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// \brief Parsed arguments: positional ones and --key value options (a flag without value maps to "").
class Args {
 public:
  /// \brief Parses argv[first..]; options listed in `flags` take no value.
  Args(int argc, char** argv, int first, const std::vector<std::string>& flags = {});
  bool has(const std::string& key) const { return opts_.count(key) > 0; }
  /// \brief The value of --key; throws UsageError if missing.
  std::string required(const std::string& key) const;
  std::string get(const std::string& key, const std::string& def) const;
  /// \brief --key as a finite double; throws UsageError naming the key.
  double getDouble(const std::string& key, double def) const;
  const std::vector<std::string>& positional() const { return pos_; }
  /// \brief Throws UsageError for any option not in `known`.
  void allowOnly(const std::vector<std::string>& known) const;

 private:
  std::map<std::string, std::string> opts_;
  std::vector<std::string> pos_;
};

/// \brief Parses "a b c ..." (spaces or commas) into finite doubles; throws UsageError naming `what`.
Eigen::VectorXd parseVector(const std::string& text, const std::string& what);

/// \brief Parses --q ("theta1 phi1 theta2 phi2 ...") against `model`: 2n finite numbers, theta_k in
/// [0, theta_max]; throws UsageError naming the problem.
Eigen::VectorXd parseConfiguration(const Args& args, const RobotModel& model);

/// \brief A subcommand: `run` returns the process exit code.
struct Command {
  std::string name, usage, summary;
  std::function<int(const Args&)> run;
  std::vector<std::string> flags;  ///< options that take no value
};

/// \brief Registers a subcommand at static-initialisation time.
struct Registrar {
  explicit Registrar(Command c);
};
std::map<std::string, Command>& registry();

/// \brief Minimal JSON writer helpers (numbers with 12 significant digits, non-finite as null).
std::string num(double v);
std::string vec(const Eigen::Ref<const Eigen::VectorXd>& v);
std::string mat(const Eigen::Ref<const Eigen::MatrixXd>& m);
std::string str(const std::string& s);

/// \brief The package's config directory (for defaults such as config/robot.yaml).
std::string packageDir();

}  // namespace cli
}  // namespace continuum_avoidance
