#pragma once

// Helpers for the rig config tests: the example configs as editable JSON, and
// the issues a config yields.

#include <gmock/gmock.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "horizon/config/load.hpp"

namespace horizon::config {

// Lets gtest print issues readably when an expectation fails.
inline void PrintTo(const ConfigIssue& issue, std::ostream* out) {
  *out << "{" << issue.path << ": " << issue.message << "}";
}

namespace testing {

using Json = nlohmann::ordered_json;

std::string example_path(const std::string& file_name);
std::string example_text(const std::string& file_name);
Json example(const std::string& file_name);

// Every issue parse_rig_config reports for `text`; empty when it loads.
std::vector<ConfigIssue> issues_of_text(const std::string& text);
std::vector<ConfigIssue> issues_of(const Json& config);

// One change to an example config, addressed by JSON pointer ("/camera/gain").
using Edit = std::function<void(Json&)>;
Edit set(const std::string& pointer, Json value);
Edit erase(const std::string& pointer);
Json edited(const std::string& file_name, const std::vector<Edit>& edits);

MATCHER_P2(Issue, path, message, "") {
  return arg.path == path && arg.message == message;
}

}  // namespace testing
}  // namespace horizon::config
