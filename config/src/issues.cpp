#include "issues.hpp"

#include <utility>

namespace horizon::config {

void Issues::add(std::string path, std::string message) {
  list_.push_back({std::move(path), std::move(message)});
}

std::string key_path(const std::string& parent, std::string_view key) {
  if (parent.empty())
    return std::string(key);
  return parent + "." + std::string(key);
}

std::string index_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

}  // namespace horizon::config
