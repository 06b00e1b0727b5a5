#include <algorithm>

#include "horizon/json/bounded_parse.hpp"

namespace horizon::bounded_json {

std::string Failure::where() const {
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

std::string Failure::message() const {
  return "invalid JSON at " + where() + ": " + reason;
}

ParseError::ParseError(Failure failure)
    : std::runtime_error(failure.message()), failure_(std::move(failure)) {}

Failure failure_at(std::string_view text, std::size_t offset, std::string reason) {
  const std::size_t at = std::min(offset, text.size());
  const std::string_view before = text.substr(0, at);
  const std::size_t line_start = before.rfind('\n');
  Failure failure;
  failure.line = 1 + static_cast<std::size_t>(std::count(before.begin(), before.end(), '\n'));
  failure.column = line_start == std::string_view::npos ? at + 1 : at - line_start;
  failure.reason = std::move(reason);
  return failure;
}

}  // namespace horizon::bounded_json
