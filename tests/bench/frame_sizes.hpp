#pragma once

// The frame sizes every pipeline benchmark runs at.

#include <cstdint>
#include <opencv2/core.hpp>

namespace horizon::bench {

// 4:3 frames of about 2, 12 and 24 megapixels.
inline cv::Size frame_size(std::int64_t megapixels) {
  if (megapixels == 2)
    return {1632, 1224};
  if (megapixels == 12)
    return {4000, 3000};
  return {5664, 4248};
}

}  // namespace horizon::bench
