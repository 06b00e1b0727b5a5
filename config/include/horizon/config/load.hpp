#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "horizon/config/rig_config.hpp"

namespace horizon::config {

// One validation failure: the JSON path of the offending value and why.
struct ConfigIssue {
  std::string path;     // e.g. "lamps[3].position_mm"
  std::string message;  // e.g. "expected 3 numbers, got 2"
};

// Thrown with every issue found in a file at once, never just the first.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string source, std::vector<ConfigIssue> issues);
  const std::string& source() const { return source_; }
  const std::vector<ConfigIssue>& issues() const { return issues_; }

 private:
  std::string source_;
  std::vector<ConfigIssue> issues_;
};

// Reads and strictly validates a rig config file. Relative paths inside it
// (state_dir, token files, sim state files, scene files) are kept as written.
RigConfig load_rig_config(const std::filesystem::path& file);

// The same from JSON text; `source` names it in messages.
RigConfig parse_rig_config(const std::string& json_text, const std::string& source);

}  // namespace horizon::config
