#pragma once

// A small tmpfs mounted over a folder (a state directory), and a filler file
// in it that takes its free space: how the integration tests and the soak run
// horizond out of disk. Mounting needs root; error() says why it failed.

#include <cstdint>
#include <filesystem>
#include <string>

namespace horizon::integration {

class TmpfsMount {
 public:
  TmpfsMount(const std::filesystem::path& where, std::uintmax_t bytes);
  // Unmounts (lazily: a daemon may still hold files there).
  ~TmpfsMount();
  TmpfsMount(const TmpfsMount&) = delete;
  TmpfsMount& operator=(const TmpfsMount&) = delete;

  const std::string& error() const { return error_; }
  // Grows the filler file (WHERE/filler) until `leave` bytes are free. The
  // daemon may be writing meanwhile, so what is free is read again and the
  // file grown again until a growth fits; false when it never did.
  bool fill_leaving(std::uintmax_t leave) const;
  void free_filler() const;

 private:
  std::filesystem::path where_;
  std::string error_;
};

std::uintmax_t free_bytes(const std::filesystem::path& folder);

}  // namespace horizon::integration
