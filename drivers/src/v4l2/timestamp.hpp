#pragma once

// When a buffer's exposure began, on std::chrono::steady_clock: the grabber
// drops frames whose exposure began before the lamp settled.

#include <linux/videodev2.h>

#include <chrono>
#include <string>

namespace horizon::drivers::v4l2 {

enum class TimestampSource {
  StartOfExposure,  // CLOCK_MONOTONIC, V4L2_BUF_FLAG_TSTAMP_SRC_SOE (uvcvideo)
  EndOfFrame,       // CLOCK_MONOTONIC, V4L2_BUF_FLAG_TSTAMP_SRC_EOF: minus the exposure
  DequeueTime,      // no monotonic stamp: our dequeue time minus the exposure
};

TimestampSource timestamp_source(std::uint32_t buffer_flags);
std::string describe(TimestampSource source);

// The start of exposure of `buffer`, given the applied exposure and when we
// dequeued it (used only when the driver's stamp is not CLOCK_MONOTONIC).
std::chrono::steady_clock::time_point exposure_start(
    const v4l2_buffer& buffer, double exposure_us,
    std::chrono::steady_clock::time_point dequeued_at);

}  // namespace horizon::drivers::v4l2
