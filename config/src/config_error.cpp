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

}  // namespace horizon::config
