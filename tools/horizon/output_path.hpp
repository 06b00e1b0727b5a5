#pragma once

// The rule every command that writes a file or folder follows: nothing is
// replaced without --force, and the output's folder must exist.

#include <filesystem>
#include <string_view>

namespace horizon::cli {

// Whether `horizon COMMAND` may write `out` (given by `option` on its command
// line); when not, says why on stderr.
bool may_write_output(std::string_view command, const std::filesystem::path& out,
                      std::string_view option, bool force);

}  // namespace horizon::cli
