#pragma once

// The pixel grid's world axes near one pixel: the homography's Jacobian. The
// normal-integration baseline treats the plane as affine in the image (a camera
// looking straight down), with the Jacobian taken at the image centre.

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "horizon/pipeline/geometry.hpp"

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

// Pixel-space unit vector toward the lamp at pixel (col, row): the world
// direction to the lamp's foot point through the Jacobian there; (0, 0)
// right under the lamp.
inline cv::Point2d toward_lamp_px(const cv::Matx33d& h, const cv::Vec3d& lamp_mm, double col,
                                  double row) {
  const cv::Point2d p = pixel_to_world(h, col, row);
  const cv::Vec2d v =
      plane_jacobian(h, col, row).inv() * cv::Vec2d(lamp_mm[0] - p.x, lamp_mm[1] - p.y);
  const double n = std::max(std::hypot(v[0], v[1]), 1e-12);
  return {v[0] / n, v[1] / n};
}

inline cv::Matx22d centre_jacobian(const cv::Matx33d& h, cv::Size size) {
  return plane_jacobian(h, 0.5 * (size.width - 1), 0.5 * (size.height - 1));
}

}  // namespace horizon::pipeline::detail
