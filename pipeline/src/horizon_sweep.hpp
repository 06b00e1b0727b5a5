#pragma once

// Step 7's sweeps (horizon.cpp): one horizon map from the events of one
// standard direction, walking every line parallel to it away from the lamp.

#include <opencv2/core.hpp>
#include <unordered_map>

#include "horizon/pipeline/horizon.hpp"

namespace horizon::pipeline::detail {

struct SweepRidge {
  cv::Vec2f point;  // the occluding point, world mm
  float height;     // mm
};

// Ridge pixels by index (row * cols + col): ridges are sparse, so their
// heights and points are kept per pixel without full-image maps.
using RidgeAt = std::unordered_map<int, SweepRidge>;

// What the walk meets at a pixel, for one direction.
struct DirectionEvents {
  cv::Mat valid;     // CV_8UC1: a ridge of the direction's own lamp
  RidgeAt ridges;    // at the valid pixels: the height, combined with the
                     // neighbours' ridges, and the occluding point
  cv::Mat opposing;  // CV_8UC1: a ridge of an opposing lamp, which stops the walk
};

// The horizon map (CV_32FC1, degrees) toward `azimuth_deg`; `world_mm` is
// every pixel's world position (world_positions).
cv::Mat sweep_horizon(const DirectionEvents& events, const cv::Matx33d& px_to_mm,
                      const cv::Mat& world_mm, double azimuth_deg, HorizonParams::Rule rule);

}  // namespace horizon::pipeline::detail
