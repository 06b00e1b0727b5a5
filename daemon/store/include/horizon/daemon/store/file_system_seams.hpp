#pragma once

// The two questions the store asks the file system that a test must be able
// to answer differently: how much space is free, and whether a hard link can
// be made (it cannot across file systems, or on some network and FAT mounts).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <system_error>

namespace horizon::daemon {

class FreeSpaceProbe {
 public:
  virtual ~FreeSpaceProbe() = default;
  // Bytes an unprivileged writer may still use on the file system of `folder`.
  virtual std::uintmax_t available_bytes(const std::filesystem::path& folder) const = 0;
};

class HardLinker {
 public:
  virtual ~HardLinker() = default;
  // Makes `link` a second name of `existing`; an error code instead of a throw,
  // because some errors mean "copy instead" rather than failure.
  virtual std::error_code hard_link(const std::filesystem::path& existing,
                                    const std::filesystem::path& link) const = 0;
};

// The real ones: std::filesystem::space(...).available and link(2).
std::shared_ptr<const FreeSpaceProbe> system_free_space();
std::shared_ptr<const HardLinker> system_hard_linker();

}  // namespace horizon::daemon
