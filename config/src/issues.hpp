#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "horizon/config/load.hpp"

namespace horizon::config {

// Collects validation issues so that a technician sees every problem of a
// file in one run instead of fixing them one at a time.
class Issues {
 public:
  void add(std::string path, std::string message);
  std::size_t count() const { return list_.size(); }
  bool empty() const { return list_.empty(); }
  // True when nothing was added since `mark` (a count() taken earlier): a
  // section is trusted by the cross-checks only when it read cleanly.
  bool none_since(std::size_t mark) const { return list_.size() == mark; }
  std::vector<ConfigIssue> take() { return std::move(list_); }

 private:
  std::vector<ConfigIssue> list_;
};

// "camera" + "sim" -> "camera.sim"; "" + "format" -> "format".
std::string key_path(const std::string& parent, std::string_view key);
// "lamps" + 3 -> "lamps[3]".
std::string index_path(const std::string& parent, std::size_t index);

}  // namespace horizon::config
