#include "timestamp.hpp"

#include <cmath>

namespace horizon::drivers::v4l2 {

// libstdc++ and libc++ build steady_clock on CLOCK_MONOTONIC, the clock V4L2
// stamps buffers with, so the two share an epoch.
static_assert(std::chrono::steady_clock::is_steady);

TimestampSource timestamp_source(std::uint32_t buffer_flags) {
  if ((buffer_flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) != V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
    return TimestampSource::DequeueTime;
  }
  return (buffer_flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) == V4L2_BUF_FLAG_TSTAMP_SRC_SOE
             ? TimestampSource::StartOfExposure
             : TimestampSource::EndOfFrame;
}

std::string describe(TimestampSource source) {
  switch (source) {
    case TimestampSource::StartOfExposure:
      return "start of exposure (driver, CLOCK_MONOTONIC)";
    case TimestampSource::EndOfFrame:
      return "end of frame minus exposure (driver, CLOCK_MONOTONIC)";
    case TimestampSource::DequeueTime:
      return "dequeue time minus exposure (the driver gives no monotonic timestamp; "
             "raise camera.v4l2.frames_to_discard)";
  }
  return "unknown";
}

std::chrono::steady_clock::time_point exposure_start(
    const v4l2_buffer& buffer, double exposure_us,
    std::chrono::steady_clock::time_point dequeued_at) {
  using std::chrono::microseconds;
  const auto exposure = microseconds(std::llround(exposure_us));
  const TimestampSource source = timestamp_source(buffer.flags);
  if (source == TimestampSource::DequeueTime) {
    return dequeued_at - exposure;
  }
  const auto stamped = std::chrono::steady_clock::time_point(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::seconds(buffer.timestamp.tv_sec) + microseconds(buffer.timestamp.tv_usec)));
  return source == TimestampSource::StartOfExposure ? stamped : stamped - exposure;
}

}  // namespace horizon::drivers::v4l2
