// The one real implementation of the V4L2 seam: straight to the kernel.
#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>

#include "horizon/drivers/v4l2/syscalls.hpp"

namespace horizon::drivers::v4l2 {

namespace {

class SystemSyscalls final : public V4l2Syscalls {
 public:
  int open(const std::string& path, int flags) override { return ::open(path.c_str(), flags); }
  int close(int fd) override { return ::close(fd); }

  // A signal during a blocking ioctl is not a failure of the device.
  int ioctl(int fd, unsigned long request, void* arg) override {
    int result = 0;
    do {
      result = ::ioctl(fd, request, arg);
    } while (result == -1 && errno == EINTR);
    return result;
  }

  void* mmap(std::size_t length, int prot, int flags, int fd, off_t offset) override {
    return ::mmap(nullptr, length, prot, flags, fd, offset);
  }
  int munmap(void* address, std::size_t length) override { return ::munmap(address, length); }
  int poll(pollfd* fds, nfds_t count, int timeout_ms) override {
    return ::poll(fds, count, timeout_ms);
  }
};

}  // namespace

std::shared_ptr<V4l2Syscalls> system_v4l2_syscalls() {
  static const std::shared_ptr<V4l2Syscalls> calls = std::make_shared<SystemSyscalls>();
  return calls;
}

}  // namespace horizon::drivers::v4l2
