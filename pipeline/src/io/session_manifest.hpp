#pragma once

#include <string>
#include <vector>

#include "horizon/pipeline/io/session.hpp"

namespace horizon::pipeline::io_detail {

// Parses session.json text, recording every problem (against "session.json")
// instead of throwing; what could be read is returned either way.
SessionManifest manifest_from_text(const std::string& json_text,
                                   std::vector<FormatProblem>& problems);

// True when a problem of this list stops a reader (Incomplete ones may not).
bool has_blocking_problem(const std::vector<FormatProblem>& problems, bool allow_incomplete);

}  // namespace horizon::pipeline::io_detail
