#include "horizon/sim/ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "marching.hpp"

namespace horizon::sim {

GroundTruth ground_truth(const Renderer& renderer) {
  const SurfaceView& surface = renderer.surface();
  const PinholeCamera& camera = renderer.setup().camera;
  GroundTruth truth;
  truth.width = camera.width;
  truth.height = camera.height;
  truth.homography_px_to_mm = camera.homography_px_to_mm();
  cv::extractChannel(surface.point_mm, truth.height_mm, 2);
  truth.normals = surface.normal.clone();
  truth.albedo = surface.albedo.clone();
  for (std::size_t k = 0; k < truth.horizons.size(); ++k) {
    truth.horizons[k] = {kStandardNames[k], 45.0 * static_cast<double>(k),
                         surface.horizon_deg[k].clone()};
  }
  for (int i = 0; i < renderer.lamp_count(); ++i) {
    const SimLamp& lamp = renderer.setup().lamps[static_cast<std::size_t>(i)];
    const LampShading& shading = renderer.shading(i);
    truth.lamps.push_back(
        {lamp.name, lamp.position_mm, shading.cast.clone(), shading.attached.clone()});
  }
  return truth;
}

double horizon_elevation_deg(const HeightField& field, cv::Point2d point_mm, double azimuth_deg) {
  const double a = azimuth_deg * std::numbers::pi / 180.0;
  const double h0 = field.height_at(point_mm.x, point_mm.y);
  const cv::Vec2d dir(std::sin(a), std::cos(a));
  // The t -> 0 limit is the tangent plane's rise, as in the swept maps.
  const cv::Vec3f n = field.normal_at(point_mm.x, point_mm.y);
  const double rise = -(n[0] * dir[0] + n[1] * dir[1]) / std::max(static_cast<double>(n[2]), 1e-6);
  const double tan_h = std::max(detail::horizon_tan(field, point_mm, h0, dir), rise);
  return std::atan(tan_h) * 180.0 / std::numbers::pi;
}

}  // namespace horizon::sim
