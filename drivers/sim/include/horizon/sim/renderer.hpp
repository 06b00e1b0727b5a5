#pragma once

// Renders the bench: what the camera sees of a scene under each lamp, with
// exact cast shadows (marched over the height field toward the true lamp
// position), stray light and a one-bounce interreflection term (docs/sim.md).

#include <array>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <vector>

#include "horizon/sim/camera_model.hpp"
#include "horizon/sim/height_field.hpp"
#include "horizon/sim/lamps.hpp"
#include "horizon/sim/scene.hpp"

namespace horizon::sim {

struct OpticsParams {
  // Ambient light from the room, as a fraction of the lamp's irradiance on the
  // plane at the origin, reduced by the sky the point sees.
  double stray_light = 0.0;
  // Strength of the one-bounce term (1: the occluded part of the sky radiates
  // like the neighbourhood's mean radiosity).
  double interreflection = 1.0;
  double interreflection_radius_mm = 4.0;  // Gaussian sigma of that neighbourhood
  // Lens fall-off toward the corners: 0 none, 1 the natural cos^4 law.
  double vignetting = 0.0;
  // Grid cells per pixel footprint on the plane (>= 2 keeps heights finer than pixels).
  double cells_per_pixel = 2.0;
};

struct RenderSetup {
  PinholeCamera camera;
  std::vector<SimLamp> lamps = standard_lamps();
  OpticsParams optics;
};

// What each pixel sees: the visible surface point and its properties (CV_32F).
struct SurfaceView {
  cv::Mat point_mm;                    // CV_32FC3, world frame
  cv::Mat normal;                      // CV_32FC3, unit, world frame
  cv::Mat albedo;                      // CV_32FC1, averaged over the pixel's footprint
  std::array<cv::Mat, 8> horizon_deg;  // CV_32FC1 per standard azimuth (N, NE, ...)
  cv::Mat sky_view;                    // CV_32FC1, cosine-weighted visible sky fraction
  cv::Mat lobe;  // CV_32FC2 (alpha, f0) of the visible point; empty when all is Lambertian
};

// Per lamp, the direct light's visibility at each pixel.
struct LampShading {
  cv::Mat irradiance;  // CV_32FC1, direct, 0 where shadowed, averaged over the pixel at edges
  cv::Mat cast;        // CV_8UC1, 255 where the surface blocks the lamp (pixel centre)
  cv::Mat attached;    // CV_8UC1, 255 where the surface faces away, n . l <= 0 (pixel centre)
  // Radiance of the specular lobe toward the camera (CV_32FC1, integrated like
  // the irradiance); empty when all is Lambertian.
  cv::Mat specular;
};

class Renderer {
 public:
  Renderer(const Scene& scene, RenderSetup setup);

  const RenderSetup& setup() const { return setup_; }
  const HeightField& height_field() const { return field_; }
  const SurfaceView& surface() const { return surface_; }
  int lamp_count() const { return static_cast<int>(setup_.lamps.size()); }

  // Cached after the first call (the shadow march is the costly part); thread-safe.
  const LampShading& shading(int lamp) const;
  // Radiance seen by the camera (relative units) with one lamp on, from the
  // cached shading (a blur and a few products: cheap, so not cached).
  cv::Mat radiance(int lamp) const;
  // Lamps add: the sum of the single-lamp images.
  cv::Mat radiance(const std::vector<bool>& lamps_on) const;

  // Any other light, uncached: the ground truth at novel lights (a lamp far
  // away stands in for a directional light).
  LampShading shade(const SimLamp& lamp) const;
  cv::Mat render(const SimLamp& lamp) const;

 private:
  cv::Mat render_lit(const SimLamp& lamp, const LampShading& lit) const;

  RenderSetup setup_;
  HeightField field_;
  SurfaceView surface_;
  mutable std::mutex cache_mutex_;
  mutable std::vector<std::unique_ptr<LampShading>> shading_;
};

// The grid a scene is rasterised on for a camera: its footprint (and the
// scene's extent), cells at most 1/cells_per_pixel of a pixel.
GridSpec grid_for(const Scene& scene, const PinholeCamera& camera, double cells_per_pixel);

// True when the scene's extent lies inside the camera's view of the plane.
bool scene_fits_view(const Scene& scene, const PinholeCamera& camera);

}  // namespace horizon::sim
