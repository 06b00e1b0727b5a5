#pragma once

// Small benches for the simulator's tests: 320 x 240 images of the default
// geometry (600 mm up, 40 degrees), noise off unless a test turns it on.

#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>

#include "horizon/sim/renderer.hpp"
#include "horizon/sim/sensor.hpp"

namespace horizon::sim::testing {

inline RenderSetup small_setup(int width = 320, int height = 240) {
  RenderSetup setup;
  setup.camera = with_size(setup.camera, width, height);
  setup.optics.stray_light = 0.0;
  setup.optics.interreflection = 0.0;
  return setup;
}

// A lamp at a compass azimuth and elevation, `distance` from the origin.
inline SimLamp lamp_at(double azimuth_deg, double elevation_deg, double distance_mm = 700.0) {
  const double a = azimuth_deg * std::numbers::pi / 180.0;
  const double e = elevation_deg * std::numbers::pi / 180.0;
  const double across = distance_mm * std::cos(e);
  return {"test", {across * std::sin(a), across * std::cos(a), distance_mm * std::sin(e)}, 1.0};
}

inline Scene flat_scene(double albedo = 1.0) {
  return white_reference_scene(albedo);
}

inline Scene scene_with(Solid solid, double albedo = 0.8) {
  Scene scene = flat_scene(albedo);
  scene.name = "test";
  scene.solids.push_back(std::move(solid));
  return scene;
}

// The world point of a pixel on the plane z = 0.
inline cv::Point2d ground_of(const PinholeCamera& camera, double col, double row) {
  const cv::Vec3d w = camera.homography_px_to_mm() * cv::Vec3d(col, row, 1.0);
  return {w[0] / w[2], w[1] / w[2]};
}

}  // namespace horizon::sim::testing
