#pragma once

#include <optional>
#include <string>

#include "issues.hpp"
#include "wording.hpp"

namespace horizon::config {

// Parses JSON text (comments allowed, so a bench's wiring can be annotated)
// through horizon/json's bounded parser. Invalid text, nesting deeper than its
// limit or a number beyond a double gives one issue naming the line and
// column and the reason; keys given twice in
// one object give an issue each, since JSON parsers keep only the last one and
// the technician would be editing a value that is never used.
std::optional<Json> parse_json_text(const std::string& text, Issues& issues);

}  // namespace horizon::config
