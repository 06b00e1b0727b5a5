#pragma once

// The exact answer the pipeline is measured against, on the camera's pixel grid.

#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "horizon/sim/renderer.hpp"

namespace horizon::sim {

struct TrueHorizon {
  std::string name;       // N, NE, ... NW
  double azimuth_deg;     // compass bearing seen from the camera
  cv::Mat elevation_deg;  // CV_32FC1, 0..90, from the height field (not from shadows)
};

struct LampTruth {
  std::string name;
  cv::Vec3d position_mm;
  cv::Mat cast;      // CV_8UC1, 255 = in cast shadow
  cv::Mat attached;  // CV_8UC1, 255 = attached shadow (n . l <= 0)
};

struct GroundTruth {
  int width = 0;
  int height = 0;
  cv::Matx33d homography_px_to_mm = cv::Matx33d::eye();  // exact, plane z = 0
  cv::Mat height_mm;  // CV_32FC1, height of the visible surface point
  cv::Mat normals;    // CV_32FC3, world frame, unit
  cv::Mat albedo;     // CV_32FC1, 1.0 = white reference
  std::array<TrueHorizon, 8> horizons;
  std::vector<LampTruth> lamps;
};

GroundTruth ground_truth(const Renderer& renderer);

// The exact horizon elevation (degrees, 0..90) at a world point of the surface
// toward a compass azimuth: max over t > 0 of atan((h(P + t dir) - h(P)) / t).
double horizon_elevation_deg(const HeightField& field, cv::Point2d point_mm, double azimuth_deg);

}  // namespace horizon::sim
