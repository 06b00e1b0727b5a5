#pragma once

// mmap streaming: the driver's buffers mapped into our memory, all queued,
// streaming on; undone (STREAMOFF, munmap, buffers freed) on destruction.

#include <linux/videodev2.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "device.hpp"

namespace horizon::drivers::v4l2 {

class MmapStream {
 public:
  // REQBUFS(buffer_count), QUERYBUF + mmap and QBUF for each buffer, STREAMON.
  MmapStream(Device& device, int buffer_count);
  ~MmapStream();
  MmapStream(const MmapStream&) = delete;
  MmapStream& operator=(const MmapStream&) = delete;

  // The next filled buffer, or nullopt when none came by `deadline`. Throws
  // DeviceGone when the device was unplugged.
  std::optional<v4l2_buffer> dequeue(std::chrono::steady_clock::time_point deadline);
  // The bytes the driver wrote into a dequeued buffer.
  std::span<const std::uint8_t> data(const v4l2_buffer& buffer) const;
  // Hands a dequeued buffer back to the driver.
  void requeue(const v4l2_buffer& buffer);

  int buffer_count() const { return static_cast<int>(mappings_.size()); }

 private:
  struct Mapping {
    void* address = nullptr;
    std::size_t length = 0;
  };

  void map_and_queue(std::uint32_t count);
  void release() noexcept;

  Device& device_;
  std::vector<Mapping> mappings_;
  bool streaming_ = false;
};

}  // namespace horizon::drivers::v4l2
