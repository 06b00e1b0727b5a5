#include "horizon/daemon/store/ids.hpp"

#include <ctime>
#include <regex>

#include "horizon/daemon/store/store_error.hpp"

namespace horizon::daemon {
namespace {

bool is_id_character(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '_' || c == '-';
}

std::tm utc_fields(std::chrono::system_clock::time_point when) {
  const std::time_t seconds = std::chrono::system_clock::to_time_t(when);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  return utc;
}

std::string format_utc(std::chrono::system_clock::time_point when, const char* format) {
  const std::tm utc = utc_fields(when);
  char text[40];
  const std::size_t length = std::strftime(text, sizeof text, format, &utc);
  return std::string(text, length);
}

}  // namespace

std::optional<std::string> id_problem(std::string_view id) {
  if (id.empty())
    return "the id is empty";
  if (id.size() > kMaxIdLength)
    return "the id is " + std::to_string(id.size()) + " characters long; at most " +
           std::to_string(kMaxIdLength) + " are allowed";
  for (const char c : id) {
    if (!is_id_character(c))
      return "the id may only contain letters, digits, '.', '_' and '-'";
  }
  if (id.front() == '.')
    return "the id must not start with '.'";
  if (id.find("..") != std::string_view::npos)
    return "the id must not contain \"..\"";
  return std::nullopt;
}

bool valid_id(std::string_view id) {
  return !id_problem(id).has_value();
}

void require_valid_id(std::string_view id, const char* kind) {
  if (auto problem = id_problem(id))
    throw StoreError(StoreErrorCode::InvalidId,
                     "\"" + std::string(id) + "\" is not a valid " + kind + " id: " + *problem);
}

std::string make_id(std::chrono::system_clock::time_point when, std::string_view name) {
  std::string id = format_utc(when, "%Y-%m-%dT%H%M%S");
  if (!name.empty())
    id += "-" + std::string(name);
  if (auto problem = id_problem(id))
    throw StoreError(StoreErrorCode::InvalidId,
                     "cannot name a session \"" + std::string(name) + "\": " + *problem);
  return id;
}

std::string iso_utc(std::chrono::system_clock::time_point when) {
  return format_utc(when, "%Y-%m-%dT%H:%M:%SZ");
}

std::optional<std::chrono::system_clock::time_point> parse_iso_utc(std::string_view text) {
  // libstdc++'s regex matches by recursion, a few frames per character: an
  // unbounded `\d+` let a fraction of 100,000 digits overflow the stack.
  // Nine digits are nanoseconds.
  static const std::regex kIso(R"((\d{4})-(\d\d)-(\d\d)T(\d\d):(\d\d):(\d\d)(\.\d{1,9})?Z)");
  std::cmatch match;
  if (!std::regex_match(text.begin(), text.end(), match, kIso))
    return std::nullopt;
  std::tm utc{};
  utc.tm_year = std::stoi(match[1]) - 1900;
  utc.tm_mon = std::stoi(match[2]) - 1;
  utc.tm_mday = std::stoi(match[3]);
  utc.tm_hour = std::stoi(match[4]);
  utc.tm_min = std::stoi(match[5]);
  utc.tm_sec = std::stoi(match[6]);
  return std::chrono::system_clock::from_time_t(timegm(&utc));
}

}  // namespace horizon::daemon
