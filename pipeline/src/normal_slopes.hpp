#pragma once

// The slopes photometric stereo's normals give a height field, per pixel step
// on the image grid: what the normal-integration baseline integrates and the
// height field (height_field.hpp) fits.

#include <algorithm>
#include <opencv2/core.hpp>

namespace horizon::pipeline::detail {

// Height change (mm) per column step and per row step, with the weight 1 where
// the normal is trusted, 0 (and a zero gradient) elsewhere.
struct PixelGradients {
  cv::Mat per_col, per_row;  // CV_32FC1
  cv::Mat weight;            // CV_32FC1
};

// `valid` CV_8UC1 (0 = no normal) or empty; `j` the grid's Jacobian
// (plane_jacobian.hpp). Slopes are clamped to tan 80 degrees.
PixelGradients pixel_gradients(const cv::Mat& normals, const cv::Mat& valid, const cv::Matx22d& j);

// The gradient on the edge between two pixels: their mean where both are
// trusted, the trusted one's where only one is, flat where neither is.
inline float edge(float ga, float gb, float wa, float wb) {
  return (ga + gb) / std::max(wa + wb, 1.0f);
}

}  // namespace horizon::pipeline::detail
