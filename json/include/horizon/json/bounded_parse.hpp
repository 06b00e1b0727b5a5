#pragma once

// The one way horizon-capture turns JSON text from a file or a request into a
// value (issue 14). nlohmann's parser is iterative, but what follows a parse
// is not: copying, comparing and dumping a value, and our own readers, recurse
// once per level of nesting, so 100,000 nested `[` overflow the stack. Text
// nested deeper than a limit is therefore refused here, as are numbers beyond
// the range of a double (nlohmann throws those as out_of_range, which callers
// catching parse_error missed) and everything nlohmann itself refuses. A
// refusal says where (line and column) and why, in plain words.

#include <cstddef>
#include <istream>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace horizon::bounded_json {

// Our own files nest at most 6 levels; 64 leaves ample room for keys we do
// not know while keeping every walk over a parsed value shallow.
inline constexpr std::size_t kMaxDepth = 64;

struct Limits {
  // Arrays and objects inside one another: `[]` is 1 level, `[[]]` 2.
  std::size_t max_depth = kMaxDepth;
  // `//` and `/* */` comments, for files a technician edits (the rig config).
  bool allow_comments = false;
};

// Why a text was refused and where. Lines and columns count from 1; a column
// counts bytes.
struct Failure {
  std::size_t line = 1;
  std::size_t column = 1;
  std::string reason;  // e.g. "the number 1e309 is too large (...)"; ASCII only

  // "line 3, column 9"
  std::string where() const;
  // "invalid JSON at line 3, column 9: <reason>"
  std::string message() const;
};

// Thrown by parse(); what() is the failure's message().
class ParseError : public std::runtime_error {
 public:
  explicit ParseError(Failure failure);
  const Failure& failure() const { return failure_; }

 private:
  Failure failure_;
};

template <class Json>
struct Parsed {
  std::optional<Json> value;  // empty when the text was refused
  Failure failure;            // why, when it was
};

// The value of `text`, or why it was refused.
template <class Json = nlohmann::json>
Parsed<Json> try_parse(std::string_view text, const Limits& limits = {});

// The value of `text`; throws ParseError when it is refused.
template <class Json = nlohmann::json>
Json parse(std::string_view text, const Limits& limits = {});

// The same for a stream (a file), read only as far as the parse goes.
template <class Json = nlohmann::json>
Parsed<Json> try_parse(std::istream& in, const Limits& limits = {});
template <class Json = nlohmann::json>
Json parse(std::istream& in, const Limits& limits = {});

// Where byte `offset` of `text` lies, as a person counts: the line (1 + the
// newlines before it) and the column (1 + the bytes since the last newline).
Failure failure_at(std::string_view text, std::size_t offset, std::string reason);

extern template Parsed<nlohmann::json> try_parse(std::string_view, const Limits&);
extern template Parsed<nlohmann::ordered_json> try_parse(std::string_view, const Limits&);
extern template nlohmann::json parse(std::string_view, const Limits&);
extern template nlohmann::ordered_json parse(std::string_view, const Limits&);
extern template Parsed<nlohmann::json> try_parse(std::istream&, const Limits&);
extern template Parsed<nlohmann::ordered_json> try_parse(std::istream&, const Limits&);
extern template nlohmann::json parse(std::istream&, const Limits&);
extern template nlohmann::ordered_json parse(std::istream&, const Limits&);

}  // namespace horizon::bounded_json
