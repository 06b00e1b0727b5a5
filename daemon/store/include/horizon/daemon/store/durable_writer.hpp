#pragma once

// Every write horizond makes under its state directory (images, manifests,
// the lamp ledger) goes through one FileWriter, and every way it can fail
// becomes a StoreError the technician can act on: DiskFull for a full disk or
// quota (what could not be written, its size, what is free), Io otherwise.
// Messages name files relative to the state directory, never by absolute path.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "horizon/daemon/store/file_system_seams.hpp"

namespace horizon::daemon {

class DurableWriter {
 public:
  // `state_dir` is where the free space is asked when a write fails.
  DurableWriter(std::shared_ptr<const FileWriter> writer,
                std::shared_ptr<const FreeSpaceProbe> free_space, std::filesystem::path state_dir);

  // Replaces `file` atomically (FileWriter::write_atomically). `what` names it
  // for the technician: "target/N.png of session 2026-…", "lamps.json".
  void write(const std::filesystem::path& file, std::span<const unsigned char> bytes,
             const std::string& what) const;
  void write(const std::filesystem::path& file, std::string_view text,
             const std::string& what) const;
  // Runs another step of storing `what` (creating its folder, copying it)
  // with the same translation of std::system_error; `bytes` is its size, 0
  // when unknown.
  void run(const std::string& what, std::uintmax_t bytes, const std::function<void()>& step) const;

 private:
  // `refused` is when the file system said no: of two writes refused in two
  // threads, the first is the cause the job reports.
  [[noreturn]] void fail(const std::string& what, std::uintmax_t bytes,
                         const std::system_error& error,
                         std::chrono::steady_clock::time_point refused) const;

  std::shared_ptr<const FileWriter> writer_;
  std::shared_ptr<const FreeSpaceProbe> free_space_;
  std::filesystem::path state_dir_;
};

}  // namespace horizon::daemon
