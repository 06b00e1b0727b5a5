#include "wording.hpp"

#include <iomanip>
#include <sstream>

namespace horizon::config {

std::string describe_kind(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return "a boolean";
    case Json::value_t::string:
      return "a string";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::object:
      return "an object";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
      return "an integer";
    case Json::value_t::number_float:
      return "a number";
    default:
      return "an unsupported value";
  }
}

std::string format_number(double value) {
  std::ostringstream text;
  text << std::setprecision(12) << value;
  return text.str();
}

namespace {

std::string join_list(std::span<const std::string_view> names, std::string_view last_separator) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0)
      text += (i + 1 == names.size()) ? last_separator : ", ";
    text += names[i];
  }
  return text;
}

}  // namespace

std::string join_alternatives(std::span<const std::string_view> names) {
  return join_list(names, " or ");
}

std::string join_all(std::span<const std::string_view> names) {
  return join_list(names, " and ");
}

std::string in_quotes(std::string_view text) {
  return "\"" + std::string(text) + "\"";
}

}  // namespace horizon::config
