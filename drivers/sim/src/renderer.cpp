#include "horizon/sim/renderer.hpp"

#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "surface.hpp"

namespace horizon::sim {

namespace {

// The lens's fall-off toward the corners (cos^4 of the angle off the axis).
cv::Mat vignetting_of(PinholeCamera camera, double strength) {
  camera.tilt_deg = {0.0, 0.0};  // the angle off the lens's own axis
  cv::Mat factor(camera.height, camera.width, CV_32FC1);
  for (int row = 0; row < camera.height; ++row) {
    for (int col = 0; col < camera.width; ++col) {
      const cv::Vec3d ray = camera.ray(col, row);
      const double cos2 = 1.0 / ray.dot(ray);
      factor.at<float>(row, col) = static_cast<float>(1.0 - strength * (1.0 - cos2 * cos2));
    }
  }
  return factor;
}

// The lamp's irradiance on the plane at the origin: the scale of the room's stray light.
double irradiance_at_origin(const SimLamp& lamp) {
  const double distance2 = lamp.position_mm.dot(lamp.position_mm);
  const double cosine = lamp.position_mm[2] / std::sqrt(distance2);
  const double beam = lamp.beam ? beam_factor(*lamp.beam, lamp.position_mm, {0.0, 0.0, 0.0}) : 1.0;
  return beam * lamp.intensity * kReferenceDistanceMm * kReferenceDistanceMm * cosine / distance2;
}

}  // namespace

GridSpec grid_for(const Scene& scene, const PinholeCamera& camera, double cells_per_pixel) {
  // Seen a little below the plane (pits), with room for the normals' differences.
  cv::Rect2d area = camera.footprint_mm(-10.0);
  const double margin = 4.0;
  area = cv::Rect2d(area.x - margin, area.y - margin, area.width + 2 * margin,
                    area.height + 2 * margin);
  const cv::Rect2d extent(-0.5 * scene.extent_mm.width, -0.5 * scene.extent_mm.height,
                          scene.extent_mm.width, scene.extent_mm.height);
  return {area | extent, camera.pixel_mm(0.0) / cells_per_pixel};
}

bool scene_fits_view(const Scene& scene, const PinholeCamera& camera) {
  const cv::Rect2d view = camera.footprint_mm(0.0);
  return scene.extent_mm.width <= view.width && scene.extent_mm.height <= view.height;
}

Renderer::Renderer(const Scene& scene, RenderSetup setup)
    : setup_(std::move(setup)),
      field_(rasterize(scene, grid_for(scene, setup_.camera, setup_.optics.cells_per_pixel))),
      surface_(detail::view_surface(field_, setup_.camera)),
      shading_(setup_.lamps.size()) {}

const LampShading& Renderer::shading(int lamp) const {
  if (lamp < 0 || lamp >= lamp_count()) {
    throw std::out_of_range("lamp index " + std::to_string(lamp) + " out of range");
  }
  const std::lock_guard lock(cache_mutex_);
  auto& cached = shading_[static_cast<std::size_t>(lamp)];
  if (!cached) {
    cached = std::make_unique<LampShading>(shade(setup_.lamps[static_cast<std::size_t>(lamp)]));
  }
  return *cached;
}

cv::Mat Renderer::radiance(int lamp) const {
  return render_lit(setup_.lamps[static_cast<std::size_t>(lamp)], shading(lamp));
}

// Direct light, stray light seen through the sky view, and one bounce: the part
// of the hemisphere hidden by the horizon radiates like the neighbourhood's mean
// radiosity (docs/sim.md, "Interreflection").
cv::Mat Renderer::render_lit(const SimLamp& lamp, const LampShading& lit) const {
  const OpticsParams& optics = setup_.optics;
  const double stray = optics.stray_light * irradiance_at_origin(lamp);
  const cv::Mat& albedo = surface_.albedo;
  cv::Mat incident = lit.irradiance + stray * surface_.sky_view;
  if (optics.interreflection > 0.0) {
    cv::Mat neighbourhood = albedo.mul(incident);
    const double sigma_px = optics.interreflection_radius_mm / setup_.camera.pixel_mm(0.0);
    cv::GaussianBlur(neighbourhood, neighbourhood, cv::Size(0, 0), sigma_px, sigma_px,
                     cv::BORDER_REPLICATE);
    cv::Mat hidden = 1.0 - surface_.sky_view;
    incident += optics.interreflection * hidden.mul(neighbourhood);
  }
  cv::Mat radiance = albedo.mul(incident);
  if (!lit.specular.empty()) {
    // The lobe reflects the lamp only: the room's light and the bounce are
    // taken as diffuse (a metal's mirror image of the room is left out).
    radiance += lit.specular;
  }
  if (optics.vignetting > 0.0) {
    radiance = radiance.mul(vignetting_of(setup_.camera, optics.vignetting));
  }
  return radiance;
}

LampShading Renderer::shade(const SimLamp& lamp) const {
  return detail::shade(field_, setup_.camera, surface_, lamp);
}

cv::Mat Renderer::render(const SimLamp& lamp) const {
  return render_lit(lamp, shade(lamp));
}

cv::Mat Renderer::radiance(const std::vector<bool>& lamps_on) const {
  cv::Mat sum = cv::Mat::zeros(setup_.camera.height, setup_.camera.width, CV_32FC1);
  for (int i = 0; i < lamp_count() && i < static_cast<int>(lamps_on.size()); ++i) {
    if (lamps_on[static_cast<std::size_t>(i)]) {
      sum += radiance(i);
    }
  }
  return sum;
}

}  // namespace horizon::sim
