// The dome rig (config/rig.sim-dome.json) as the sim rig mapping builds it:
// unequal lamps, a tilted camera, reflector beams and JPEG frames.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "horizon/config/load.hpp"
#include "horizon/drivers/sim_rig.hpp"

namespace horizon::sim {
namespace {

drivers::SimRig dome_rig(const drivers::SimRigOverrides& overrides = {}) {
  const config::RigConfig rig =
      config::load_rig_config(std::string(HORIZON_SOURCE_DIR) + "/config/rig.sim-dome.json");
  return drivers::sim_rig_from_config(rig, overrides);
}

TEST(DomeRig, LampsStandAtTheirElevationsAndDistances) {
  const drivers::SimRig rig = dome_rig();
  // name, elevation (degrees), distance (mm): config/rig.sim-dome.json, rounded to 0.1 mm.
  const std::vector<std::tuple<std::string, double, double>> expected{
      {"N", 28, 400}, {"NE", 47, 520}, {"E", 63, 600}, {"SE", 35, 330},
      {"S", 15, 250}, {"SW", 55, 480}, {"W", 40, 300}, {"NW", 22, 380}};
  ASSERT_EQ(rig.bench.render.lamps.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const SimLamp& lamp = rig.bench.render.lamps[i];
    const auto& [name, elevation, distance] = expected[i];
    const cv::Vec3d p = lamp.position_mm;
    EXPECT_EQ(lamp.name, name);
    EXPECT_NEAR(std::sqrt(p.dot(p)), distance, 0.1) << name;
    EXPECT_NEAR(std::atan2(p[2], std::hypot(p[0], p[1])) * 180.0 / std::numbers::pi, elevation,
                0.05)
        << name;
    ASSERT_TRUE(lamp.beam.has_value()) << name;
    EXPECT_DOUBLE_EQ(lamp.beam->angle_deg, 24.0);
    EXPECT_DOUBLE_EQ(lamp.beam->edge_deg, 16.0);
    EXPECT_LE(std::hypot(lamp.beam->aim_mm[0], lamp.beam->aim_mm[1]), 10.0) << name;
  }
}

TEST(DomeRig, CameraIsTiltedAndFramesTheCoin) {
  const drivers::SimRig rig = dome_rig();
  const PinholeCamera& camera = rig.bench.render.camera;
  EXPECT_EQ(camera.tilt_deg, cv::Vec2d(0.6, -0.4));
  EXPECT_DOUBLE_EQ(camera.height_mm, 650.0);
  // coin-on-foam's 60 mm view at 650 mm: a 5.3-degree lens.
  EXPECT_NEAR(2.0 * camera.height_mm * std::tan(camera.fov_deg * std::numbers::pi / 360.0), 60.0,
              1e-9);
  EXPECT_TRUE(scene_fits_view(rig.bench.scene, camera));
  EXPECT_EQ(rig.camera.sensor.jpeg_quality, 90);
  EXPECT_EQ(rig.camera.sensor.bit_depth, 8);
  EXPECT_EQ(rig.camera.sensor.response, ResponseCurve::Srgb);
}

TEST(DomeRig, TheIdealBenchHasNoJpeg) {
  drivers::SimRigOverrides ideal;
  ideal.noise = config::NoiseLevel::None;
  const drivers::SimRig rig = dome_rig(ideal);
  EXPECT_EQ(rig.camera.sensor.jpeg_quality, 0);
  EXPECT_EQ(rig.camera.sensor.bit_depth, 16);
  EXPECT_TRUE(rig.bench.render.lamps[0].beam.has_value());  // the lamps stay what they are
}

TEST(DomeRig, BadSimKeysNameTheirJsonPath) {
  const std::string text = R"({"format": "horizon-rig/1", "name": "x",
    "lamps": [{"name": "N", "position_mm": [0, 495, 495], "relay_channel": 0}],
    "relays": {"backend": "sim"},
    "camera": {"backend": "sim", "sim": {"tilt_deg": [0.5], "jpeg_quality": 101,
               "lamp_beam": {"angle_deg": 0, "colour": 1}}}})";
  try {
    config::parse_rig_config(text, "test");
    FAIL() << "accepted";
  } catch (const config::ConfigError& error) {
    std::vector<std::string> paths;
    for (const config::ConfigIssue& issue : error.issues()) {
      paths.push_back(issue.path);
    }
    const auto has = [&](const std::string& path) {
      return std::find(paths.begin(), paths.end(), path) != paths.end();
    };
    EXPECT_TRUE(has("camera.sim.tilt_deg")) << error.what();
    EXPECT_TRUE(has("camera.sim.jpeg_quality")) << error.what();
    EXPECT_TRUE(has("camera.sim.lamp_beam.angle_deg")) << error.what();
    EXPECT_TRUE(has("camera.sim.lamp_beam.colour")) << error.what();
  }
}

}  // namespace
}  // namespace horizon::sim
