#pragma once

// Step 2 of DESIGN.md: the target plane's geometry. A homography maps pixels to
// world millimetres on z = 0; lamps are positional, so every pixel has its own
// direction and distance to every lamp.

#include <cmath>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

namespace horizon::pipeline {

struct CheckerboardSpec {
  int inner_cols = 9;  // inner corners along a board row
  int inner_rows = 6;
  double square_mm = 5.0;
};

struct GeometryParams {
  double max_rms_mm = 0.25;  // a fit worse than this means a bent board or a bad detection
};

struct PlaneGeometry {
  cv::Matx33d px_to_mm = cv::Matx33d::eye();
  double rms_mm = 0.0;  // residual of the checkerboard fit; 0 for an explicit homography
  int corners = 0;      // corners used in the fit
};

// Thrown when the geometry cannot be established; what() says why in plain words.
class GeometryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Finds the inner corners (sub-pixel), orders them to the world frame (x to
// the image right, y to the image top, origin at the grid centre) and fits the
// pixel -> mm homography. Throws GeometryError when the board is not found or
// the residual exceeds params.max_rms_mm.
PlaneGeometry fit_checkerboard(const cv::Mat& image, const CheckerboardSpec& board,
                               const GeometryParams& params = {});

// Validates an explicit homography (finite, invertible). Throws GeometryError.
PlaneGeometry explicit_geometry(const cv::Matx33d& px_to_mm);

// World position (mm, on z = 0) of pixel centre (col, row).
inline cv::Point2d pixel_to_world(const cv::Matx33d& h, double col, double row) {
  const double w = h(2, 0) * col + h(2, 1) * row + h(2, 2);
  return {(h(0, 0) * col + h(0, 1) * row + h(0, 2)) / w,
          (h(1, 0) * col + h(1, 1) * row + h(1, 2)) / w};
}

// CV_32FC2 map of every pixel's world (x, y) in mm.
cv::Mat world_positions(const cv::Matx33d& px_to_mm, cv::Size size);

// Unit vector from world point p (z = 0) to the lamp, and the distance.
struct LampRay {
  cv::Vec3f direction;
  float distance_mm;
};

inline LampRay lamp_ray(const cv::Vec3d& lamp_mm, float x_mm, float y_mm) {
  const float dx = static_cast<float>(lamp_mm[0]) - x_mm;
  const float dy = static_cast<float>(lamp_mm[1]) - y_mm;
  const float dz = static_cast<float>(lamp_mm[2]);
  const float d = std::sqrt(dx * dx + dy * dy + dz * dz);
  return {{dx / d, dy / d, dz / d}, d};
}

}  // namespace horizon::pipeline
