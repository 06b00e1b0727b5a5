#include "ridge_scenes.hpp"

#include "analytic_bench.hpp"
#include "horizon/pipeline/geometry.hpp"

namespace horizon::pipeline::testing {

cv::Matx33d ridge_homography() {
  return test_homography(kRidgeSize, 0.1);
}

LampShadows lit_everywhere() {
  LampShadows s;
  s.ratio = cv::Mat(kRidgeSize, CV_32FC1, cv::Scalar(1.0));
  s.shadow = cv::Mat::zeros(kRidgeSize, CV_8UC1);
  s.attached = cv::Mat::zeros(kRidgeSize, CV_8UC1);
  s.cast = cv::Mat::zeros(kRidgeSize, CV_8UC1);
  s.valid = cv::Mat(kRidgeSize, CV_8UC1, cv::Scalar(255));
  return s;
}

LampShadows wall_shadow(const cv::Vec3d& lamp_mm, double height_mm) {
  LampShadows s = lit_everywhere();
  const cv::Matx33d h = ridge_homography();
  const double wall_y = pixel_to_world(h, 0, kWallRow + 0.5).y;
  const double wall_x0 = pixel_to_world(h, kWallFirstCol - 0.5, 0).x;
  const double wall_x1 = pixel_to_world(h, kWallEndCol - 0.5, 0).x;
  for (int row = kWallRow + 1; row < kRidgeSize.height; ++row) {
    for (int col = 0; col < kRidgeSize.width; ++col) {
      // Where the ray from the pixel to the lamp crosses the wall's plane, and how high.
      const cv::Point2d p = pixel_to_world(h, col, row);
      const double t = (wall_y - p.y) / (lamp_mm[1] - p.y);
      const double x = p.x + t * (lamp_mm[0] - p.x);
      const double z = t * lamp_mm[2];
      if (x >= wall_x0 && x < wall_x1 && z < height_mm) {
        s.cast.at<std::uint8_t>(row, col) = 255;
        s.shadow.at<std::uint8_t>(row, col) = 255;
        s.ratio.at<float>(row, col) = 0.1F;
      }
    }
  }
  return s;
}

}  // namespace horizon::pipeline::testing
