#include "scratch_dir.hpp"

#include <stdlib.h>

#include <stdexcept>
#include <system_error>

namespace horizon::testing {
namespace fs = std::filesystem;

namespace {

fs::path parent_for(ScratchDir::Medium medium) {
  std::error_code error;
  if (medium == ScratchDir::Medium::memory_if_available && fs::is_directory("/dev/shm", error))
    return "/dev/shm";
  return fs::temp_directory_path();
}

}  // namespace

ScratchDir::ScratchDir(std::string_view prefix, Medium medium) {
  const fs::path parent = parent_for(medium);
  // mkdtemp picks a name no other test process holds, and creates it.
  std::string pattern = (parent / (std::string(prefix) + "-XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr)
    throw std::runtime_error("cannot create a scratch folder under " + parent.string());
  path_ = pattern;
}

ScratchDir::~ScratchDir() {
  std::error_code ignored;
  fs::remove_all(path_, ignored);
}

}  // namespace horizon::testing
