#include "horizon/sim/camera_model.hpp"

#include <algorithm>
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

cv::Matx33d PinholeCamera::rotation() const {
  const double a = tilt_deg[0] * std::numbers::pi / 180.0;
  const double b = tilt_deg[1] * std::numbers::pi / 180.0;
  const cv::Matx33d rx(1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a));
  const cv::Matx33d ry(std::cos(b), 0, std::sin(b), 0, 1, 0, -std::sin(b), 0, std::cos(b));
  return ry * rx;
}

cv::Vec3d PinholeCamera::ray(double col, double row) const {
  const double f = focal_px();
  const cv::Point2d c = principal_point();
  const cv::Vec3d level((col - c.x) / f, -(row - c.y) / f, -1.0);
  if (!tilted()) {
    return level;
  }
  const cv::Vec3d turned = rotation() * level;
  return turned / -turned[2];
}

double PinholeCamera::pixel_mm(double z_mm) const {
  return (height_mm - z_mm) / focal_px();
}

cv::Matx33d PinholeCamera::homography_px_to_mm() const {
  const double s = pixel_mm(0.0);
  const cv::Point2d c = principal_point();
  if (!tilted()) {
    return {s, 0.0, -s * c.x, 0.0, -s, s * c.y, 0.0, 0.0, 1.0};
  }
  // The ray r = R A (col, row, 1) meets z = 0 at x = -h r_x / r_z, y = -h r_y / r_z.
  const double f = focal_px();
  const cv::Matx33d a(1.0 / f, 0.0, -c.x / f, 0.0, -1.0 / f, c.y / f, 0.0, 0.0, -1.0);
  const cv::Matx33d h = cv::Matx33d::diag({-height_mm, -height_mm, 1.0}) * rotation() * a;
  return h * (1.0 / h(2, 2));
}

cv::Rect2d PinholeCamera::footprint_mm(double z_mm) const {
  if (tilted()) {
    // The image's corners seen on the plane z: the ray's z component is -1.
    cv::Point2d low(1e300, 1e300);
    cv::Point2d high(-1e300, -1e300);
    for (const double col : {-0.5, width - 0.5}) {
      for (const double row : {-0.5, height - 0.5}) {
        const cv::Vec3d r = ray(col, row);
        const cv::Point2d p(r[0] * (height_mm - z_mm), r[1] * (height_mm - z_mm));
        low = {std::min(low.x, p.x), std::min(low.y, p.y)};
        high = {std::max(high.x, p.x), std::max(high.y, p.y)};
      }
    }
    return {low.x, low.y, high.x - low.x, high.y - low.y};
  }
  const double s = pixel_mm(z_mm);
  const double half_w = 0.5 * width * s;
  const double half_h = 0.5 * height * s;
  return {-half_w, -half_h, 2.0 * half_w, 2.0 * half_h};
}

cv::Point2d PinholeCamera::project(const cv::Point3d& world_mm) const {
  const double f = focal_px();
  const cv::Point2d c = principal_point();
  if (tilted()) {
    // Into the camera frame (R^T), where the camera looks along -z.
    const cv::Vec3d p = rotation().t() * cv::Vec3d(world_mm.x, world_mm.y, world_mm.z - height_mm);
    return {c.x + f * p[0] / -p[2], c.y - f * p[1] / -p[2]};
  }
  const double depth = height_mm - world_mm.z;
  return {c.x + f * world_mm.x / depth, c.y - f * world_mm.y / depth};
}

PinholeCamera with_size(PinholeCamera camera, int width, int height) {
  camera.width = width;
  camera.height = height;
  return camera;
}

}  // namespace horizon::sim
