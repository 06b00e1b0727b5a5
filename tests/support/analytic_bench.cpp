#include "analytic_bench.hpp"

#include <algorithm>
#include <cmath>

#include "horizon/pipeline/geometry.hpp"
#include "horizon/pipeline/io/directions.hpp"

namespace horizon::pipeline::testing {
namespace {

constexpr double kPi = 3.14159265358979323846;

cv::Vec3f bump_normal(const cv::Point2d& p) {
  const double radius = 6.0, centre_below = 3.0;
  const double r2 = p.x * p.x + p.y * p.y;
  if (r2 >= radius * radius - centre_below * centre_below)
    return {0, 0, 1};
  const double z = std::sqrt(radius * radius - r2);
  return {static_cast<float>(p.x / radius), static_cast<float>(p.y / radius),
          static_cast<float>(z / radius)};
}

float printed_albedo(const cv::Point2d& p) {
  const int parity =
      static_cast<int>(std::floor(p.x / 2.0)) + static_cast<int>(std::floor(p.y / 2.0));
  return parity % 2 == 0 ? 0.3f : 0.8f;
}

}  // namespace

std::vector<cv::Vec3d> lamp_positions() {
  std::vector<cv::Vec3d> lamps;
  for (int k = 0; k < 8; ++k) {
    const double azimuth = k * kPi / 4.0;  // compass: N = +y, E = +x
    lamps.emplace_back(495.0 * std::sin(azimuth), 495.0 * std::cos(azimuth), 495.0);
  }
  return lamps;
}

cv::Matx33d test_homography(cv::Size size, double mm_per_px) {
  const double half = 0.5 * mm_per_px;
  return {mm_per_px, 0.0, -half * (size.width - 1), 0.0, -mm_per_px, half * (size.height - 1), 0.0,
          0.0,       1.0};
}

cv::Mat render_checkerboard(const cv::Matx33d& px_to_mm, cv::Size size, int inner_cols,
                            int inner_rows, double square_mm, bool flipped) {
  cv::Mat image(size, CV_8UC1);
  const double half_w = 0.5 * (inner_cols + 1) * square_mm;
  const double half_h = 0.5 * (inner_rows + 1) * square_mm;
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      for (int col = 0; col < size.width; ++col) {
        double sum = 0;
        for (int sy = 0; sy < 4; ++sy) {
          for (int sx = 0; sx < 4; ++sx) {
            const cv::Point2d p =
                pixel_to_world(px_to_mm, col - 0.375 + 0.25 * sx, row - 0.375 + 0.25 * sy);
            const double u = p.x + half_w, v = p.y + half_h;
            const bool inside = u >= 0 && v >= 0 && u < 2 * half_w && v < 2 * half_h;
            const int parity = static_cast<int>(std::floor(u / square_mm)) +
                               static_cast<int>(std::floor(v / square_mm));
            sum += inside && ((parity % 2 == 0) != flipped) ? 40 : 200;
          }
        }
        image.at<uchar>(row, col) = static_cast<uchar>(sum / 16.0);
      }
    }
  });
  return image;
}

AnalyticScene bump_scene(cv::Size size, const cv::Matx33d& px_to_mm) {
  AnalyticScene scene{cv::Mat(size, CV_32FC3), cv::Mat(size, CV_32FC1)};
  for (int row = 0; row < size.height; ++row) {
    for (int col = 0; col < size.width; ++col) {
      const cv::Point2d p = pixel_to_world(px_to_mm, col, row);
      scene.normals.at<cv::Vec3f>(row, col) = bump_normal(p);
      scene.albedo.at<float>(row, col) = printed_albedo(p);
    }
  }
  return scene;
}

AnalyticScene flat_white_scene(cv::Size size) {
  return {cv::Mat(size, CV_32FC3, cv::Scalar(0, 0, 1)), cv::Mat(size, CV_32FC1, 1.0)};
}

cv::Mat render(const AnalyticScene& scene, const cv::Vec3d& lamp, const cv::Matx33d& px_to_mm) {
  const cv::Size size = scene.albedo.size();
  cv::Mat image(size, CV_16UC1);
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      for (int col = 0; col < size.width; ++col) {
        const cv::Point2d p = pixel_to_world(px_to_mm, col, row);
        const LampRay ray = lamp_ray(lamp, static_cast<float>(p.x), static_cast<float>(p.y));
        const float falloff = 2.0e5f / (ray.distance_mm * ray.distance_mm);
        const cv::Vec3f n = scene.normals.at<cv::Vec3f>(row, col);
        const float linear =
            scene.albedo.at<float>(row, col) * std::max(0.0f, n.dot(ray.direction)) * falloff;
        image.at<ushort>(row, col) = cv::saturate_cast<ushort>(linear * 65535.0f);
      }
    }
  });
  return image;
}

Session bump_session(cv::Size size, double mm_per_px, bool with_checkerboard) {
  Session session;
  const cv::Matx33d h = test_homography(size, mm_per_px);
  session.manifest.id = "analytic-bump";
  if (with_checkerboard) {
    session.manifest.geometry.checkerboard =
        CheckerboardGeometry{"checkerboard.png", 9, 6, 5.0, ""};
    session.images.checkerboard = render_checkerboard(h, size, 9, 6, 5.0);
  } else {
    session.manifest.geometry.homography_px_to_mm = h;
  }
  const AnalyticScene scene = bump_scene(size, h);
  const AnalyticScene white = flat_white_scene(size);
  const std::vector<cv::Vec3d> lamps = lamp_positions();
  for (size_t k = 0; k < lamps.size(); ++k) {
    session.manifest.lamps.push_back({kStandardDirections[k].name, lamps[k]});
    // The white reference peaks near 0.5 of full scale, as an exposure would be set.
    session.images.white[kStandardDirections[k].name] = render(white, lamps[k], h);
    session.images.target[kStandardDirections[k].name] = render(scene, lamps[k], h);
  }
  return session;
}

double angle_deg(const cv::Vec3f& a, const cv::Vec3f& b) {
  const double cosine = std::clamp(static_cast<double>(a.dot(b)), -1.0, 1.0);
  return std::acos(cosine) * 180.0 / kPi;
}

}  // namespace horizon::pipeline::testing
