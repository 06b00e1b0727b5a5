#include "horizon/daemon/store/file_system_seams.hpp"

#include <unistd.h>

#include <cerrno>

#include "horizon/daemon/store/store_error.hpp"
#include "horizon/pipeline/io/atomic_file.hpp"

namespace horizon::daemon {
namespace {

namespace fs = std::filesystem;

class SystemFreeSpace final : public FreeSpaceProbe {
 public:
  std::uintmax_t available_bytes(const fs::path& folder) const override {
    std::error_code error;
    const fs::space_info space = fs::space(folder, error);
    if (error)
      throw StoreError(StoreErrorCode::Io, "cannot find out how much space is free on " +
                                               folder.string() + ": " + error.message());
    return space.available;
  }
};

class SystemHardLinker final : public HardLinker {
 public:
  std::error_code hard_link(const fs::path& existing, const fs::path& link) const override {
    if (::link(existing.c_str(), link.c_str()) == 0)
      return {};
    return {errno, std::generic_category()};
  }
};

class SystemFileWriter final : public FileWriter {
 public:
  void write_atomically(const fs::path& file, std::span<const unsigned char> bytes) const override {
    pipeline::write_file_atomically(file, bytes);
  }
};

}  // namespace

std::shared_ptr<const FreeSpaceProbe> system_free_space() {
  return std::make_shared<SystemFreeSpace>();
}

std::shared_ptr<const HardLinker> system_hard_linker() {
  return std::make_shared<SystemHardLinker>();
}

std::shared_ptr<const FileWriter> system_file_writer() {
  return std::make_shared<SystemFileWriter>();
}

}  // namespace horizon::daemon
