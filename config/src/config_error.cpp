#include <stdexcept>
#include <utility>

#include "horizon/config/load.hpp"

namespace horizon::config {
namespace {

std::string describe(const std::string& source, const std::vector<ConfigIssue>& issues) {
  std::string text =
      source + ": " + std::to_string(issues.size()) + (issues.size() == 1 ? " error" : " errors");
  for (const auto& issue : issues) {
    text += "\n  " + (issue.path.empty() ? std::string("(top level)") : issue.path) + ": " +
            issue.message;
  }
  return text;
}

}  // namespace

ConfigError::ConfigError(std::string source, std::vector<ConfigIssue> issues)
    : std::runtime_error(describe(source, issues)),
      source_(std::move(source)),
      issues_(std::move(issues)) {}

const Lamp& RigConfig::lamp(const std::string& lamp_name) const {
  for (const auto& candidate : lamps) {
    if (candidate.name == lamp_name)
      return candidate;
  }
  throw std::out_of_range("no lamp named '" + lamp_name + "' in rig config");
}

}  // namespace horizon::config
