#pragma once

// What the store asks of the file system that a test must be able to answer
// differently: how much space is free, whether a hard link can be made (it
// cannot across file systems, or on some network and FAT mounts), and whether
// a write reaches the disk (it does not when the disk is full).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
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

class FileWriter {
 public:
  virtual ~FileWriter() = default;
  // Replaces `file` with `bytes` atomically and durably (temporary file, fsync,
  // rename, fsync of the folder); throws std::system_error with the errno
  // (ENOSPC when the disk is full) and leaves `file` as it was.
  virtual void write_atomically(const std::filesystem::path& file,
                                std::span<const unsigned char> bytes) const = 0;
};

// The real ones: std::filesystem::space(...).available, link(2) and
// pipeline::write_file_atomically.
std::shared_ptr<const FreeSpaceProbe> system_free_space();
std::shared_ptr<const HardLinker> system_hard_linker();
std::shared_ptr<const FileWriter> system_file_writer();

}  // namespace horizon::daemon
