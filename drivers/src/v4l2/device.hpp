#pragma once

// An open V4L2 node: the file descriptor, the seam it is reached through and
// its path (for the technician's messages). Closed on destruction.

#include <memory>
#include <string>

#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/v4l2/syscalls.hpp"

namespace horizon::drivers::v4l2 {

class Device {
 public:
  // Opens `path` read-write and non-blocking; throws HardwareFault naming it.
  Device(std::shared_ptr<V4l2Syscalls> calls, std::string path);
  ~Device();
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  // The raw call: -1 with errno set on failure.
  int ioctl(unsigned long request, void* arg);
  // Throws the fault for errno, naming the device and `what` (e.g. "VIDIOC_S_FMT").
  void ioctl_or_throw(unsigned long request, void* arg, const std::string& what);

  V4l2Syscalls& calls() { return *calls_; }
  int fd() const { return fd_; }
  const std::string& path() const { return path_; }

 private:
  std::shared_ptr<V4l2Syscalls> calls_;
  std::string path_;
  int fd_ = -1;
};

// The fault for a failed call on the camera at `path`: ENODEV is DeviceGone,
// EBUSY DeviceBusy, anything else IoError.
HardwareFault fault_from_errno(int error, const std::string& path, const std::string& what);

// "the camera /dev/video0 disappeared; check its USB cable"
HardwareFault device_gone(const std::string& path);

}  // namespace horizon::drivers::v4l2
