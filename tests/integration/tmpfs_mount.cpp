#include "tmpfs_mount.hpp"

#include <fcntl.h>
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace horizon::integration {

namespace fs = std::filesystem;

TmpfsMount::TmpfsMount(const fs::path& where, std::uintmax_t bytes) : where_(where) {
  const std::string options = "size=" + std::to_string(bytes);
  if (::geteuid() != 0) {
    error_ = "mounting a tmpfs takes root";
  } else if (::mount("tmpfs", where.c_str(), "tmpfs", 0, options.c_str()) != 0) {
    error_ = std::strerror(errno);
  }
}

TmpfsMount::~TmpfsMount() {
  if (error_.empty()) {
    ::umount2(where_.c_str(), MNT_DETACH);
  }
}

bool TmpfsMount::fill_leaving(std::uintmax_t leave) const {
  const fs::path file = where_ / "filler";
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) {
    return false;
  }
  off_t size = ::lseek(fd, 0, SEEK_END);
  int result = ENOSPC;
  for (int attempt = 0; attempt < 50 && result == ENOSPC; ++attempt) {
    const std::uintmax_t available = free_bytes(where_);
    const auto growth = static_cast<off_t>(available > leave ? available - leave : 0);
    result = growth > 0 ? ::posix_fallocate(fd, size, growth) : 0;
    if (result == 0) {
      size += growth;
    }
  }
  ::close(fd);
  return result == 0;
}

void TmpfsMount::free_filler() const {
  std::error_code ignored;
  fs::remove(where_ / "filler", ignored);
}

std::uintmax_t free_bytes(const fs::path& folder) {
  struct statvfs stats {};
  ::statvfs(folder.c_str(), &stats);
  return static_cast<std::uintmax_t>(stats.f_bavail) * stats.f_frsize;
}

}  // namespace horizon::integration
