#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace horizon::testing {

// A fresh folder for one test, removed with all it holds when the object
// goes. The tests of the store, the sequencer, the sim backends, the pipeline's
// files and the integration suite all use this one.
class ScratchDir {
 public:
  enum class Medium {
    temp_dir,  // the system's temporary folder
    // /dev/shm when there is one: the store fsyncs every image and manifest,
    // which costs tens of milliseconds each on a disk and nothing in memory.
    memory_if_available,
  };

  explicit ScratchDir(std::string_view prefix = "horizon-test", Medium medium = Medium::temp_dir);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace horizon::testing
