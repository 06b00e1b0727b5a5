#pragma once

// Reading the daemon's JSON leniently: a field that is missing or of another
// type reads as empty, so a newer daemon with more (or fewer) keys still
// prints what it can instead of throwing a type error at the technician.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace horizon::client {

inline std::string string_field(const nlohmann::json& object, const char* key) {
  if (!object.is_object())
    return "";
  const auto it = object.find(key);
  if (it == object.end())
    return "";
  if (it->is_string())
    return it->get<std::string>();
  if (it->is_number())
    return it->dump();
  return "";
}

inline std::optional<double> number_field(const nlohmann::json& object, const char* key) {
  if (!object.is_object())
    return std::nullopt;
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number())
    return std::nullopt;
  return it->get<double>();
}

inline std::optional<bool> bool_field(const nlohmann::json& object, const char* key) {
  if (!object.is_object())
    return std::nullopt;
  const auto it = object.find(key);
  if (it == object.end() || !it->is_boolean())
    return std::nullopt;
  return it->get<bool>();
}

}  // namespace horizon::client
