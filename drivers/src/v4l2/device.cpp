#include "device.hpp"

#include <fcntl.h>

#include <cerrno>
#include <cstring>

namespace horizon::drivers::v4l2 {

namespace {

HardwareFault open_fault(int error, const std::string& path) {
  const std::string cause = std::strerror(error);
  switch (error) {
    case ENOENT:
    case ENXIO:
    case ENODEV:
      return HardwareFault(FaultCode::DeviceNotFound,
                           "no camera at " + path + " (" + cause +
                               "); check that it is plugged in and that camera.v4l2.device "
                               "names it (v4l2-ctl --list-devices lists them)");
    case EBUSY:
      return HardwareFault(FaultCode::DeviceBusy,
                           "the camera " + path + " is in use by another program; close it");
    case EACCES:
    case EPERM:
      return HardwareFault(FaultCode::IoError, "no permission to open the camera " + path +
                                                   "; add the daemon's user to the 'video' group");
    default:
      return HardwareFault(FaultCode::IoError, "cannot open the camera " + path + ": " + cause);
  }
}

}  // namespace

HardwareFault device_gone(const std::string& path) {
  return HardwareFault(FaultCode::DeviceGone,
                       "the camera " + path + " disappeared; check its USB cable");
}

HardwareFault fault_from_errno(int error, const std::string& path, const std::string& what) {
  if (error == ENODEV) {
    return device_gone(path);
  }
  const std::string cause = std::strerror(error);
  if (error == EBUSY) {
    return HardwareFault(FaultCode::DeviceBusy, "the camera " + path + " is busy (" + what + ": " +
                                                    cause + "); another program may be using it");
  }
  return HardwareFault(FaultCode::IoError, "the camera " + path + " failed " + what + ": " + cause);
}

Device::Device(std::shared_ptr<V4l2Syscalls> calls, std::string path)
    : calls_(std::move(calls)), path_(std::move(path)) {
  fd_ = calls_->open(path_, O_RDWR | O_NONBLOCK);
  if (fd_ < 0) {
    throw open_fault(errno, path_);
  }
}

Device::~Device() {
  if (fd_ >= 0) {
    calls_->close(fd_);
  }
}

int Device::ioctl(unsigned long request, void* arg) {
  return calls_->ioctl(fd_, request, arg);
}

void Device::ioctl_or_throw(unsigned long request, void* arg, const std::string& what) {
  if (ioctl(request, arg) < 0) {
    throw fault_from_errno(errno, path_, what);
  }
}

}  // namespace horizon::drivers::v4l2
