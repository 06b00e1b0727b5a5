#pragma once

// Decoding a request target ("/sessions/a%20b/relight?azimuth=30"): the path
// and the query, percent-decoded and checked to be UTF-8, as routes see them.

#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace horizon::daemon::api::wire {

// True when `text` is well-formed UTF-8 (no overlong forms, no surrogates,
// nothing beyond U+10FFFF) without control characters below U+0020 or DEL.
bool is_printable_utf8(std::string_view text);

// "%41b+c" -> "Ab+c" (or "Ab c" with plus_is_space, as in a query); nullopt
// when a '%' is not followed by two hex digits.
std::optional<std::string> percent_decode(std::string_view text, bool plus_is_space);

struct DecodedTarget {
  std::string path;
  std::map<std::string, std::string> query;  // the first of a repeated key wins
};

// The reason a target cannot be served, or its decoded parts. Only the origin
// form ("/path?query") is served: no absolute URL, no "*".
struct TargetProblem {
  std::string code;  // "invalid_path" or "invalid_argument"
  std::string message;
};
std::optional<TargetProblem> decode_target(std::string_view target, DecodedTarget& out);

}  // namespace horizon::daemon::api::wire
