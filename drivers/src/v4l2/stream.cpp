#include "stream.hpp"

#include <poll.h>
#include <sys/mman.h>

#include <cerrno>

namespace horizon::drivers::v4l2 {

namespace {

v4l2_buffer capture_buffer(std::uint32_t index = 0) {
  v4l2_buffer buffer{};
  buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buffer.memory = V4L2_MEMORY_MMAP;
  buffer.index = index;
  return buffer;
}

int request_buffers(Device& device, std::uint32_t count) {
  v4l2_requestbuffers request{};
  request.count = count;
  request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  request.memory = V4L2_MEMORY_MMAP;
  if (device.ioctl(VIDIOC_REQBUFS, &request) < 0) {
    return -1;
  }
  return static_cast<int>(request.count);
}

int milliseconds_until(std::chrono::steady_clock::time_point deadline) {
  const auto left =
      std::chrono::ceil<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
  return static_cast<int>(std::max<std::chrono::milliseconds::rep>(left.count(), 0));
}

}  // namespace

MmapStream::MmapStream(Device& device, int buffer_count) : device_(device) {
  const int granted = request_buffers(device_, static_cast<std::uint32_t>(buffer_count));
  if (granted < 0) {
    throw fault_from_errno(errno, device_.path(), "VIDIOC_REQBUFS");
  }
  // One buffer would leave the driver nowhere to write while we convert.
  if (granted < 2) {
    request_buffers(device_, 0);
    throw HardwareFault(FaultCode::IoError, "the camera " + device_.path() + " granted only " +
                                                std::to_string(granted) +
                                                " capture buffers; at least 2 are needed");
  }
  try {
    map_and_queue(static_cast<std::uint32_t>(granted));
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (device_.ioctl(VIDIOC_STREAMON, &type) < 0) {
      if (errno == ENOSPC) {
        throw HardwareFault(FaultCode::IoError,
                            "the camera " + device_.path() +
                                " cannot stream: not enough USB bandwidth; give it a USB port "
                                "of its own, or a smaller size or MJPG");
      }
      throw fault_from_errno(errno, device_.path(), "VIDIOC_STREAMON");
    }
    streaming_ = true;
  } catch (...) {
    release();
    throw;
  }
}

MmapStream::~MmapStream() {
  release();
}

void MmapStream::map_and_queue(std::uint32_t count) {
  for (std::uint32_t index = 0; index < count; ++index) {
    v4l2_buffer buffer = capture_buffer(index);
    device_.ioctl_or_throw(VIDIOC_QUERYBUF, &buffer, "VIDIOC_QUERYBUF");
    void* address = device_.calls().mmap(buffer.length, PROT_READ | PROT_WRITE, MAP_SHARED,
                                         device_.fd(), static_cast<off_t>(buffer.m.offset));
    if (address == MAP_FAILED) {
      throw fault_from_errno(errno, device_.path(), "mmap of a capture buffer");
    }
    mappings_.push_back({address, buffer.length});
  }
  for (std::uint32_t index = 0; index < count; ++index) {
    v4l2_buffer buffer = capture_buffer(index);
    device_.ioctl_or_throw(VIDIOC_QBUF, &buffer, "VIDIOC_QBUF");
  }
}

// Errors are ignored: an unplugged camera fails every call, and the memory and
// the descriptor must be given back all the same.
void MmapStream::release() noexcept {
  if (streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    device_.ioctl(VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  for (const Mapping& mapping : mappings_) {
    device_.calls().munmap(mapping.address, mapping.length);
  }
  mappings_.clear();
  request_buffers(device_, 0);
}

std::optional<v4l2_buffer> MmapStream::dequeue(std::chrono::steady_clock::time_point deadline) {
  for (;;) {
    pollfd ready{device_.fd(), POLLIN, 0};
    const int polled = device_.calls().poll(&ready, 1, milliseconds_until(deadline));
    if (polled < 0 && errno == EINTR) {
      continue;
    }
    if (polled < 0) {
      throw fault_from_errno(errno, device_.path(), "poll");
    }
    if (polled == 0) {
      return std::nullopt;
    }
    // POLLIN or POLLERR: the dequeue says which (an unplugged camera: ENODEV).
    v4l2_buffer buffer = capture_buffer();
    if (device_.ioctl(VIDIOC_DQBUF, &buffer) == 0) {
      if (buffer.index >= mappings_.size()) {
        throw HardwareFault(FaultCode::IoError,
                            "the camera " + device_.path() + " returned an unknown buffer index");
      }
      return buffer;
    }
    if (errno != EAGAIN) {
      throw fault_from_errno(errno, device_.path(), "VIDIOC_DQBUF");
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      return std::nullopt;
    }
  }
}

std::span<const std::uint8_t> MmapStream::data(const v4l2_buffer& buffer) const {
  const Mapping& mapping = mappings_.at(buffer.index);
  const std::size_t used = std::min<std::size_t>(buffer.bytesused, mapping.length);
  return {static_cast<const std::uint8_t*>(mapping.address), used};
}

void MmapStream::requeue(const v4l2_buffer& buffer) {
  v4l2_buffer again = capture_buffer(buffer.index);
  device_.ioctl_or_throw(VIDIOC_QBUF, &again, "VIDIOC_QBUF");
}

}  // namespace horizon::drivers::v4l2
