#include "output_path.hpp"

#include <iostream>

namespace horizon::cli {

bool may_write_output(std::string_view command, const std::filesystem::path& out,
                      std::string_view option, bool force) {
  if (std::filesystem::exists(out) && !force) {
    std::cerr << "horizon " << command << ": " << out.string() << " already exists; choose another "
              << option << " or pass --force to replace it\n";
    return false;
  }
  const std::filesystem::path folder = std::filesystem::absolute(out).parent_path();
  if (!std::filesystem::is_directory(folder)) {
    std::cerr << "horizon " << command << ": " << out.string() << ": the folder " << folder.string()
              << " does not exist\n";
    return false;
  }
  return true;
}

}  // namespace horizon::cli
