#pragma once

#include <cstdint>

namespace horizon::pipeline::detail {

// A set pixel of the pipeline's CV_8UC1 masks (shadow, cast, ridge): OpenCV's
// convention, so a mask written out for debugging shows white.
inline constexpr std::uint8_t kOn = 255;

}  // namespace horizon::pipeline::detail
