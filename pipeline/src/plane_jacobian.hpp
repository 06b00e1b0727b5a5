#pragma once

// The pixel grid's world axes near one pixel: the homography's Jacobian. The
// normal-integration baseline treats the plane as affine in the image (a camera
// looking straight down), with the Jacobian taken at the image centre.

#include <opencv2/core.hpp>

namespace horizon::pipeline::detail {

// Columns: the world (x, y) displacement in mm of one column step and of one
// row step, at pixel (col, row).
inline cv::Matx22d plane_jacobian(const cv::Matx33d& h, double col, double row) {
  const double w = h(2, 0) * col + h(2, 1) * row + h(2, 2);
  const double x = (h(0, 0) * col + h(0, 1) * row + h(0, 2)) / w;
  const double y = (h(1, 0) * col + h(1, 1) * row + h(1, 2)) / w;
  return {(h(0, 0) - x * h(2, 0)) / w, (h(0, 1) - x * h(2, 1)) / w, (h(1, 0) - y * h(2, 0)) / w,
          (h(1, 1) - y * h(2, 1)) / w};
}

inline cv::Matx22d centre_jacobian(const cv::Matx33d& h, cv::Size size) {
  return plane_jacobian(h, 0.5 * (size.width - 1), 0.5 * (size.height - 1));
}

}  // namespace horizon::pipeline::detail
