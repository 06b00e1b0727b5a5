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

// Reads and strictly validates a rig config file (docs/config.md). Relative
// paths inside it (state_dir, token files, sim state files, scene files) are
// kept as written. Throws ConfigError listing every issue; a missing or
// unreadable file, or text that is not JSON, is a single issue with an empty
// path. Lamps come back in the order of kLampNames, whatever the file's order.
RigConfig load_rig_config(const std::filesystem::path& file);

// The same from JSON text; `source` names it in messages.
RigConfig parse_rig_config(const std::string& json_text, const std::string& source);

}  // namespace horizon::config
