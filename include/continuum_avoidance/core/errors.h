#pragma once
/// \file errors.h
/// \brief Exceptions thrown at construction and configuration time (never inside the control loop).

#include <stdexcept>
#include <string>
#include <vector>

namespace continuum_avoidance {

/// \brief A configuration file or parameter set is malformed.
///
/// what() names the source (file), every offending key and its problem, one per line, for example
/// `config/robot.yaml: segments[1].length: must be > 0 m (got -0.15)`.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& source, std::vector<std::string> problems);
  /// \brief The file (or other source) the problems were found in.
  const std::string& source() const { return source_; }
  /// \brief One "key: problem" string per problem found.
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::string source_;
  std::vector<std::string> problems_;
};

/// \brief Collects "key: problem" messages so that a loader reports every problem at once.
class ProblemList {
 public:
  /// \brief Adds one problem for `key`.
  void add(const std::string& key, const std::string& problem) { items_.push_back(key + ": " + problem); }
  bool empty() const { return items_.empty(); }
  const std::vector<std::string>& items() const { return items_; }
  /// \brief Throws ConfigError(source, problems) if any problem was added.
  void throwIfAny(const std::string& source) const;

 private:
  std::vector<std::string> items_;
};

}  // namespace continuum_avoidance
