#include "continuum_avoidance/core/errors.h"

namespace continuum_avoidance {
namespace {
std::string formatProblems(const std::string& source, const std::vector<std::string>& problems) {
  std::string msg;
  for (size_t i = 0; i < problems.size(); ++i) {
    if (i) msg += "\n";
    msg += source + ": " + problems[i];
  }
  if (problems.empty()) msg = source + ": invalid";
  return msg;
}
}  // namespace

ConfigError::ConfigError(const std::string& source, std::vector<std::string> problems)
    : std::runtime_error(formatProblems(source, problems)), source_(source), problems_(std::move(problems)) {}

void ProblemList::throwIfAny(const std::string& source) const {
  if (!items_.empty()) throw ConfigError(source, items_);
}

}  // namespace continuum_avoidance
