#pragma once

// Keeping every file a manifest names inside its folder.

#include <filesystem>
#include <optional>
#include <string>

namespace horizon::pipeline::io_detail {

// Why `file` (as written in a manifest) may not be used, or nothing when it
// is a relative path that stays inside the folder when read lexically.
std::optional<std::string> lexical_path_problem(const std::string& file);

// Why `folder/file` resolves outside `folder` once symbolic links are
// followed, or nothing. Only meaningful for an existing file.
std::optional<std::string> symlink_escape_problem(const std::filesystem::path& folder,
                                                  const std::string& file);

}  // namespace horizon::pipeline::io_detail
