#include "horizon/sim/ground_truth.hpp"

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
  const double tan_h = detail::horizon_tan(field, point_mm, h0, {std::sin(a), std::cos(a)});
  return std::atan(tan_h) * 180.0 / std::numbers::pi;
}

}  // namespace horizon::sim
