#include "horizon/sim/camera_model.hpp"

#include <cmath>
#include <numbers>

namespace horizon::sim {

double PinholeCamera::focal_px() const {
  const double half_fov = fov_deg * std::numbers::pi / 360.0;
  return 0.5 * width / std::tan(half_fov);
}

cv::Point2d PinholeCamera::principal_point() const {
  return {0.5 * (width - 1), 0.5 * (height - 1)};
}

cv::Vec3d PinholeCamera::ray(double col, double row) const {
  const double f = focal_px();
  const cv::Point2d c = principal_point();
  return {(col - c.x) / f, -(row - c.y) / f, -1.0};
}

double PinholeCamera::pixel_mm(double z_mm) const {
  return (height_mm - z_mm) / focal_px();
}

cv::Matx33d PinholeCamera::homography_px_to_mm() const {
  const double s = pixel_mm(0.0);
  const cv::Point2d c = principal_point();
  return {s, 0.0, -s * c.x, 0.0, -s, s * c.y, 0.0, 0.0, 1.0};
}

cv::Rect2d PinholeCamera::footprint_mm(double z_mm) const {
  const double s = pixel_mm(z_mm);
  const double half_w = 0.5 * width * s;
  const double half_h = 0.5 * height * s;
  return {-half_w, -half_h, 2.0 * half_w, 2.0 * half_h};
}

cv::Point2d PinholeCamera::project(const cv::Point3d& world_mm) const {
  const double depth = height_mm - world_mm.z;
  const double f = focal_px();
  const cv::Point2d c = principal_point();
  return {c.x + f * world_mm.x / depth, c.y - f * world_mm.y / depth};
}

PinholeCamera with_size(PinholeCamera camera, int width, int height) {
  camera.width = width;
  camera.height = height;
  return camera;
}

}  // namespace horizon::sim
