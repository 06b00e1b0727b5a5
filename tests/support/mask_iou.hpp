#pragma once

#include <opencv2/core.hpp>

namespace horizon::testing {

// Intersection over union of two 8-bit masks (non-zero is in): 1 when both
// are empty.
inline double mask_iou(const cv::Mat& a, const cv::Mat& b) {
  const double both = cv::countNonZero(a & b);
  const double any = cv::countNonZero(a | b);
  return any > 0 ? both / any : 1.0;
}

}  // namespace horizon::testing
