#pragma once

// The thin seam between the V4L2 camera and the kernel: the six system calls
// it makes, so tests can put a device-emulating fake behind it (the way
// v4l-utils routes its calls through a table in utils/common/v4l-helpers.h).
// Each call behaves like the syscall of the same name: -1 (or MAP_FAILED) with
// errno set on failure.

#include <poll.h>
#include <sys/types.h>

#include <cstddef>
#include <memory>
#include <string>

namespace horizon::drivers::v4l2 {

class V4l2Syscalls {
 public:
  virtual ~V4l2Syscalls() = default;

  virtual int open(const std::string& path, int flags) = 0;
  virtual int close(int fd) = 0;
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  virtual void* mmap(std::size_t length, int prot, int flags, int fd, off_t offset) = 0;
  virtual int munmap(void* address, std::size_t length) = 0;
  virtual int poll(pollfd* fds, nfds_t count, int timeout_ms) = 0;
};

// The real calls into the kernel.
std::shared_ptr<V4l2Syscalls> system_v4l2_syscalls();

}  // namespace horizon::drivers::v4l2
