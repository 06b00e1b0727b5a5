#include "folder_paths.hpp"

#include <algorithm>
#include <system_error>

namespace horizon::pipeline::io_detail {
namespace fs = std::filesystem;

std::optional<std::string> lexical_path_problem(const std::string& file) {
  if (file.empty())
    return "the file name is empty";
  const fs::path path(file);
  if (path.is_absolute() || path.has_root_name() || path.has_root_directory())
    return "\"" + file + "\" is an absolute path; files must be relative to the folder";
  const fs::path normal = path.lexically_normal();
  if (normal.empty() || *normal.begin() == ".." || normal == ".")
    return "\"" + file + "\" points outside the folder";
  return std::nullopt;
}

namespace {

bool is_inside(const fs::path& inner, const fs::path& outer) {
  const auto differ = std::mismatch(outer.begin(), outer.end(), inner.begin(), inner.end());
  return differ.first == outer.end();
}

}  // namespace

std::optional<std::string> symlink_escape_problem(const fs::path& folder, const std::string& file) {
  std::error_code error;
  const fs::path real_folder = fs::canonical(folder, error);
  const fs::path real_file = error ? fs::path() : fs::canonical(folder / file, error);
  if (error)
    return std::nullopt;  // a missing file is reported as missing, not as an escape
  if (is_inside(real_file, real_folder))
    return std::nullopt;
  return "a symbolic link leads outside the folder (to " + real_file.string() + ")";
}

}  // namespace horizon::pipeline::io_detail
