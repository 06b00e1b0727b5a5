// Pixel-area integration of the direct light at edges (surface.hpp).

#include <opencv2/imgproc.hpp>
#include <utility>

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

// The mean irradiance and specular radiance over 2 x 2 sub-pixel rays.
std::pair<float, float> pixel_mean(const HeightField& field, const PinholeCamera& camera,
                                   const SimLamp& lamp, int row, int col) {
  float irradiance = 0.0F;
  float specular = 0.0F;
  const cv::Point3d c = camera.center();
  for (const double dr : {-0.25, 0.25}) {
    for (const double dc : {-0.25, 0.25}) {
      const cv::Point3d p = first_hit(field, c, camera.ray(col + dc, row + dr));
      const cv::Vec3d n(field.normal_at(p.x, p.y));
      const Direct direct =
          direct_light(field, {p.x, p.y, p.z}, n, lamp, field.lobe_at(p.x, p.y), {c.x, c.y, c.z});
      irradiance += direct.irradiance;
      specular += direct.specular;
    }
  }
  return {0.25F * irradiance, 0.25F * specular};
}

}  // namespace

void integrate_edges(const HeightField& field, const PinholeCamera& camera,
                     const SurfaceView& surface, const SimLamp& lamp, LampShading& shading) {
  const cv::Mat edges = edge_pixels(shading, surface, 3.0 * camera.pixel_mm(0.0));
  cv::parallel_for_(cv::Range(0, edges.rows), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const std::uint8_t* edge = edges.ptr<std::uint8_t>(row);
      float* irradiance = shading.irradiance.ptr<float>(row);
      float* specular = shading.specular.empty() ? nullptr : shading.specular.ptr<float>(row);
      for (int col = 0; col < edges.cols; ++col) {
        if (edge[col] != 0) {
          const auto [mean_irradiance, mean_specular] = pixel_mean(field, camera, lamp, row, col);
          irradiance[col] = mean_irradiance;
          if (specular != nullptr) {
            specular[col] = mean_specular;
          }
        }
      }
    }
  });
}

}  // namespace horizon::sim::detail
