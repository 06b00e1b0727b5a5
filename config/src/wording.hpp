#pragma once

// How values and lists are worded in messages for the technician.

#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>

namespace horizon::config {

using Json = nlohmann::ordered_json;  // keeps the file's key order for messages

// "a string", "a number", "an array", ... for "expected X, got <this>".
std::string describe_kind(const Json& value);
// 20000 -> "20000", 2.5 -> "2.5", -5.0 -> "-5": numbers as a person writes them.
std::string format_number(double value);
// {"a", "b", "c"} -> "a, b or c".
std::string join_alternatives(std::span<const std::string_view> names);
// {"a", "b", "c"} -> "a, b and c".
std::string join_all(std::span<const std::string_view> names);
// "text" -> "\"text\"", so that empty and odd values stay visible.
std::string in_quotes(std::string_view text);

}  // namespace horizon::config
