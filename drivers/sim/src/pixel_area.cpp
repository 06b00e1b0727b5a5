// Pixel-area integration of the direct light at edges (surface.hpp).

#include <opencv2/imgproc.hpp>

#include "marching.hpp"
#include "surface.hpp"

namespace horizon::sim::detail {

namespace {

// Pixels whose 3 x 3 neighbourhood holds more than one light state, or a jump
// in height no slope under about 56 degrees makes (3 pixels' size over 2 pixels).
cv::Mat edge_pixels(const LampShading& shading, const SurfaceView& surface, double jump_mm) {
  const cv::Mat state = shading.cast / 255 + shading.attached / 255 * 2;
  const cv::Mat box = cv::Mat::ones(3, 3, CV_8U);
  cv::Mat low;
  cv::Mat high;
  cv::erode(state, low, box);
  cv::dilate(state, high, box);
  cv::Mat edges = low != high;
  cv::Mat height;
  cv::extractChannel(surface.point_mm, height, 2);
  cv::erode(height, low, box);
  cv::dilate(height, high, box);
  edges |= (high - low) > jump_mm;
  return edges;
}

float pixel_mean(const HeightField& field, const PinholeCamera& camera, const SimLamp& lamp,
                 int row, int col) {
  float sum = 0.0F;
  for (const double dr : {-0.25, 0.25}) {
    for (const double dc : {-0.25, 0.25}) {
      const cv::Point3d p = first_hit(field, camera.center(), camera.ray(col + dc, row + dr));
      const cv::Vec3d n(field.normal_at(p.x, p.y));
      sum += direct_light(field, {p.x, p.y, p.z}, n, lamp).irradiance;
    }
  }
  return 0.25F * sum;
}

}  // namespace

void integrate_edges(const HeightField& field, const PinholeCamera& camera,
                     const SurfaceView& surface, const SimLamp& lamp, LampShading& shading) {
  const cv::Mat edges = edge_pixels(shading, surface, 3.0 * camera.pixel_mm(0.0));
  cv::parallel_for_(cv::Range(0, edges.rows), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const std::uint8_t* edge = edges.ptr<std::uint8_t>(row);
      float* irradiance = shading.irradiance.ptr<float>(row);
      for (int col = 0; col < edges.cols; ++col) {
        if (edge[col] != 0) {
          irradiance[col] = pixel_mean(field, camera, lamp, row, col);
        }
      }
    }
  });
}

}  // namespace horizon::sim::detail
