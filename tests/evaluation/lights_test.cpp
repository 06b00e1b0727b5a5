// The lights `horizon eval` scores at, and the simulator's truth at a novel
// (directional) light: a lamp far away, checked against the geometry of a
// box's shadow and against the exact horizon maps.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "horizon/sim/ground_truth.hpp"
#include "horizon/tools/evaluation.hpp"

namespace horizon::tools {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

TEST(EvaluationLights, ThirtyTwoNovelLights) {
  const std::vector<EvaluationLight> lights = novel_lights();
  ASSERT_EQ(lights.size(), 32U);
  std::map<std::string, std::vector<double>> azimuths;
  for (const EvaluationLight& light : lights) {
    EXPECT_EQ(light.light.kind, pipeline::RelightLight::Kind::directional) << light.name;
    EXPECT_EQ(light.captured_lamp, -1);
    azimuths[light.group].push_back(light.light.azimuth_deg);
    const double expected_elevation = light.group == "novel-20"   ? 20.0
                                      : light.group == "novel-30" ? 30.0
                                      : light.group == "novel-60" ? 60.0
                                                                  : 45.0;
    EXPECT_EQ(light.light.elevation_deg, expected_elevation) << light.name;
  }
  ASSERT_EQ(azimuths.size(), 4U);
  for (const auto& [group, values] : azimuths) {
    ASSERT_EQ(values.size(), 8U) << group;
    const double offset = group == "novel-45-between" ? 22.5 : 0.0;
    for (std::size_t k = 0; k < 8; ++k) {
      EXPECT_DOUBLE_EQ(values[k], offset + 45.0 * static_cast<double>(k)) << group;
    }
  }
  EXPECT_EQ(lights[0].name, "N el 20");
  EXPECT_EQ(lights[23].name, "NW el 60");
  EXPECT_EQ(lights[24].name, "NNE el 45");
  EXPECT_EQ(lights[31].name, "NNW el 45");
}

TEST(EvaluationLights, FarLampPointsAlongTheDirection) {
  const sim::SimLamp lamp = far_lamp("x", 22.5, 45.0);
  EXPECT_NEAR(cv::norm(lamp.position_mm), kFarLampDistanceMm, 1e-6);
  const cv::Vec3d u = lamp.position_mm / cv::norm(lamp.position_mm);
  EXPECT_NEAR(std::atan2(u[0], u[1]) * kDeg, 22.5, 1e-9);  // compass: from North toward East
  EXPECT_NEAR(std::asin(u[2]) * kDeg, 45.0, 1e-9);
  // Irradiance 1 facing the lamp, as a standard lamp of intensity 1 at 700 mm.
  const double d = kFarLampDistanceMm / sim::kReferenceDistanceMm;
  EXPECT_NEAR(lamp.intensity, d * d, 1e-3);
  EXPECT_THROW(far_lamp("x", 0.0, 0.0), std::invalid_argument);
}

TEST(EvaluationLights, CapturedLampsArePositionalAtTheirTruePositions) {
  sim::GroundTruth truth;
  truth.lamps.push_back({"N", {0.0, 495.0, 495.0}, {}, {}});
  truth.lamps.push_back({"W", {-495.0, 0.0, 495.0}, {}, {}});
  const std::vector<EvaluationLight> lights = captured_lights(truth);
  ASSERT_EQ(lights.size(), 2U);
  EXPECT_EQ(lights[1].name, "W");
  EXPECT_EQ(lights[1].group, "captured");
  EXPECT_EQ(lights[1].captured_lamp, 1);
  EXPECT_EQ(lights[1].light.kind, pipeline::RelightLight::Kind::positional);
  EXPECT_EQ(lights[1].light.position_mm, cv::Vec3d(-495.0, 0.0, 495.0));
  EXPECT_NEAR(lights[0].light.azimuth_deg, 0.0, 1e-9);
  EXPECT_NEAR(lights[1].light.azimuth_deg, 270.0, 1e-9);
  EXPECT_NEAR(lights[1].light.elevation_deg, 45.0, 1e-9);
}

// 320 x 240 of a 20-degree view (0.66 mm per pixel), direct light only.
sim::RenderSetup narrow_setup() {
  sim::RenderSetup setup;
  setup.camera.fov_deg = 20.0;
  setup.camera = sim::with_size(setup.camera, 320, 240);
  setup.optics.stray_light = 0.0;
  setup.optics.interreflection = 0.0;
  setup.optics.cells_per_pixel = 4.0;
  return setup;
}

sim::Scene scene_of(std::vector<sim::Solid> solids) {
  sim::Scene scene = sim::white_reference_scene(0.8);
  scene.name = "test";
  scene.solids = std::move(solids);
  return scene;
}

cv::Point2d ground_of(const sim::PinholeCamera& camera, double col, double row) {
  const cv::Vec3d w = camera.homography_px_to_mm() * cv::Vec3d(col, row, 1.0);
  return {w[0] / w[2], w[1] / w[2]};
}

// A wall along y, 15 mm high, its east face at x = -20 mm, lit from the West:
// the shadow on the ground runs from the face to -20 + h / tan(el).
TEST(NovelLightTruth, FarLampShadowOfAWallIsHeightOverTanElevation) {
  const sim::RenderSetup setup = narrow_setup();
  const double h = 15.0;
  const double face_x = -20.0;
  const sim::Renderer renderer(
      scene_of({{sim::Box{{{face_x - 5.0, 0.0}, 0.0}, {10.0, 120.0}, h}, sim::Combine::Max, {}}}),
      setup);
  const double pixel_mm = setup.camera.pixel_mm(0.0);
  const int row = 120;
  for (const double elevation : {20.0, 30.0, 45.0, 60.0}) {
    const sim::LampShading shading = renderer.shade(far_lamp("W", 270.0, elevation));
    const double expected_end = face_x + h / std::tan(elevation / kDeg);
    // The last shadowed ground pixel east of the face, and the first lit one after it.
    double last_shadow_x = face_x;
    int shadowed = 0;
    for (int col = 0; col < setup.camera.width; ++col) {
      const double x = ground_of(setup.camera, col, row).x;
      if (x > face_x + pixel_mm && shading.cast.at<uchar>(row, col)) {
        last_shadow_x = x;
        ++shadowed;
      }
    }
    EXPECT_NEAR(last_shadow_x, expected_end, 1.5 * pixel_mm) << "elevation " << elevation;
    EXPECT_NEAR(shadowed * pixel_mm, expected_end - face_x, 2.0 * pixel_mm)
        << "elevation " << elevation;
    // A lit ground pixel sees the light at `elevation`: irradiance sin(el).
    const int lit_col = setup.camera.width - 10;
    ASSERT_EQ(shading.cast.at<uchar>(row, lit_col), 0);
    EXPECT_NEAR(shading.irradiance.at<float>(row, lit_col), std::sin(elevation / kDeg), 1e-3);
  }
}

// At a standard azimuth the far lamp's cast shadow is where the exact horizon
// toward it is above the light (and the surface faces the light), up to the
// pixels along shadow edges where the grid's sweep and the march differ.
TEST(NovelLightTruth, FarLampAgreesWithExactHorizonMaps) {
  const sim::RenderSetup setup = narrow_setup();
  const sim::Renderer renderer(
      scene_of({{sim::Box{{{-30.0, 10.0}, 20.0}, {14.0, 20.0}, 12.0}, sim::Combine::Max, {}},
                {sim::Cylinder{{{25.0, -15.0}, 0.0}, 8.0, 6.0}, sim::Combine::Max, {}},
                {sim::Bump{{{10.0, 30.0}, 0.0}, 4.0, 6.0}, sim::Combine::Add, {}}}),
      setup);
  const sim::GroundTruth truth = sim::ground_truth(renderer);
  for (const int k : {0, 2, 5, 6}) {
    for (const double elevation : {20.0, 45.0}) {
      const sim::TrueHorizon& horizon = truth.horizons[static_cast<std::size_t>(k)];
      const sim::LampShading shading =
          renderer.shade(far_lamp(horizon.name, horizon.azimuth_deg, elevation));
      cv::Mat hidden = horizon.elevation_deg > elevation;
      cv::bitwise_and(hidden, shading.attached == 0, hidden);
      cv::Mat differ;
      cv::bitwise_xor(hidden, shading.cast, differ);
      const int cast = cv::countNonZero(shading.cast);
      const int wrong = cv::countNonZero(differ);
      EXPECT_GT(cast, 200) << horizon.name << " el " << elevation;
      EXPECT_LT(wrong, 0.02 * cast)
          << horizon.name << " el " << elevation << ": " << wrong << " of " << cast << " px differ";
    }
  }
}

}  // namespace
}  // namespace horizon::tools
