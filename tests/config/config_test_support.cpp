#include "config_test_support.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace horizon::config::testing {

std::string example_path(const std::string& file_name) {
  return std::string(HORIZON_SOURCE_DIR) + "/config/" + file_name;
}

std::string example_text(const std::string& file_name) {
  std::ifstream stream(example_path(file_name));
  if (!stream)
    throw std::runtime_error("cannot open example config " + example_path(file_name));
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

Json example(const std::string& file_name) {
  return Json::parse(example_text(file_name));
}

std::vector<ConfigIssue> issues_of_text(const std::string& text) {
  try {
    parse_rig_config(text, "test.json");
  } catch (const ConfigError& error) {
    return error.issues();
  }
  return {};
}

std::vector<ConfigIssue> issues_of(const Json& config) {
  return issues_of_text(config.dump(2));
}

Edit set(const std::string& pointer, Json value) {
  return [pointer, value](Json& config) { config[Json::json_pointer(pointer)] = value; };
}

Edit erase(const std::string& pointer) {
  return [pointer](Json& config) {
    const Json::json_pointer target(pointer);
    Json& parent = config[target.parent_pointer()];
    if (parent.is_array())
      parent.erase(std::stoul(target.back()));
    else
      parent.erase(target.back());
  };
}

Json edited(const std::string& file_name, const std::vector<Edit>& edits) {
  Json config = example(file_name);
  for (const auto& edit : edits)
    edit(config);
  return config;
}

}  // namespace horizon::config::testing
