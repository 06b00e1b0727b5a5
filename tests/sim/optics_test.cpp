// The physical model of the light: inverse square and cosine, exact cast shadows.

#include <gtest/gtest.h>

#include "horizon/sim/ground_truth.hpp"
#include "sim_test_support.hpp"

namespace horizon::sim {
namespace {

using testing::ground_of;
using testing::lamp_at;
using testing::small_setup;

// A white plane gives radiance = intensity * cos(incidence) * (700 / d)^2 exactly,
// through the whole chain to the 16-bit frame.
TEST(Optics, FlatWhitePlaneFollowsInverseSquareAndCosine) {
  RenderSetup setup = small_setup();
  setup.lamps = {standard_lamps()[1]};  // NE: the corners are at different distances
  const Renderer renderer(white_reference_scene(), setup);
  const SensorParams sensor = sensor_preset(NoisePreset::None);
  const ExposedFrame frame = expose(renderer.radiance(0), Exposure{}, sensor, 1, 0);
  const cv::Vec3d lamp = setup.lamps[0].position_mm;
  const std::vector<cv::Point> pixels{{160, 120}, {0, 0}, {319, 0}, {0, 239}, {319, 239}};
  for (const cv::Point& px : pixels) {
    const cv::Point2d p = ground_of(setup.camera, px.x, px.y);
    const cv::Vec3d to_lamp = lamp - cv::Vec3d(p.x, p.y, 0.0);
    const double d = cv::norm(to_lamp);
    const double expected = (to_lamp[2] / d) * (700.0 * 700.0) / (d * d) * sensor.sensitivity;
    const double measured = frame.image.at<std::uint16_t>(px) / 65535.0;
    EXPECT_NEAR(measured / expected, 1.0, 0.005) << "pixel " << px;
  }
}

// The shadow's far end lies where the line from the lamp over the box's edge meets the
// ground: length h / tan(e) with e the lamp's elevation seen from that edge.
void expect_shadow_length(double box_height, double elevation_deg) {
  RenderSetup setup = small_setup();
  setup.lamps = {lamp_at(270.0, elevation_deg)};  // West: the shadow falls East
  const double half = 20.0;
  const Renderer renderer(
      testing::scene_with(
          {Box{{{0.0, 0.0}, 0.0}, {2 * half, 2 * half}, box_height}, Combine::Max, {}}),
      setup);
  const cv::Vec3d lamp = setup.lamps[0].position_mm;
  const double tan_e = (lamp[2] - box_height) / (half - lamp[0]);
  const double far_end_x = half + box_height / tan_e;
  const int row = 120;
  const double far_col =
      setup.camera.project({far_end_x, ground_of(setup.camera, 0, row).y, 0.0}).x;
  // Measured on the rendered image: the first pixel east of the box as bright as lit ground.
  const cv::Mat& image = renderer.radiance(0);
  const float lit = image.at<float>(row, 315);
  int col = 160;
  while (col < 320 && image.at<float>(row, col) > 0.5F * lit) {
    ++col;  // across the lit top of the box
  }
  while (col < 320 && image.at<float>(row, col) <= 0.5F * lit) {
    ++col;  // across the shadow
  }
  const int first_lit = col;
  EXPECT_NEAR(first_lit - 0.5, far_col, 1.0) << "h " << box_height << " e " << elevation_deg;
  const cv::Mat& cast = renderer.shading(0).cast;
  EXPECT_EQ(cv::countNonZero(cast.row(row).colRange(0, 140)), 0) << "no shadow toward the lamp";
  EXPECT_GT(cv::countNonZero(cast.row(row).colRange(160, 320)), 5) << "shadow away from the lamp";
}

TEST(Optics, BoxShadowLengthMatchesTrueLampPosition) {
  expect_shadow_length(20.0, 45.0);
  expect_shadow_length(10.0, 30.0);
  expect_shadow_length(25.0, 60.0);
}

// On a hemisphere: attached where the analytic normal faces away from the lamp, no
// cast shadow on its own (convex) surface, and a cast shadow on the ground beyond it
// exactly where the ray to the lamp passes through the sphere.
TEST(Optics, HemisphereAttachedAndCastMasks) {
  RenderSetup setup = small_setup();
  setup.lamps = {lamp_at(270.0, 30.0)};
  const double radius = 25.0;
  const Renderer renderer(
      testing::scene_with({Hemisphere{{{0.0, 0.0}, 0.0}, radius}, Combine::Max, {}}), setup);
  const cv::Vec3d lamp = setup.lamps[0].position_mm;
  const LampShading& shading = renderer.shading(0);
  int sphere_pixels = 0, attached_wrong = 0, cast_on_sphere = 0, ground_wrong = 0, ground_cast = 0;
  for (int row = 0; row < 240; ++row) {
    for (int col = 0; col < 320; ++col) {
      const cv::Vec3d p(renderer.surface().point_mm.at<cv::Vec3f>(row, col));
      const bool attached = shading.attached.at<std::uint8_t>(row, col) != 0;
      const bool cast = shading.cast.at<std::uint8_t>(row, col) != 0;
      const cv::Vec3d l = cv::normalize(lamp - p);
      if (p[2] > 1.0) {
        ++sphere_pixels;
        const double n_dot_l = cv::normalize(p).dot(l);
        attached_wrong += (std::abs(n_dot_l) > 0.05 && attached != (n_dot_l <= 0.0)) ? 1 : 0;
        cast_on_sphere += cast ? 1 : 0;
      } else if (p[2] < 0.01) {
        // Distance from the sphere's centre to the ray from the ground point toward the lamp.
        const double miss = cv::norm(p - p.dot(l) * l);
        const bool expected = miss < radius && p.dot(l) < 0.0;
        // Right at the rim the normal sees the rim, so the pixel may be attached instead.
        ground_wrong += (std::abs(miss - radius) > 1.5 && expected != (cast || attached)) ? 1 : 0;
        ground_cast += cast ? 1 : 0;
      }
    }
  }
  EXPECT_GT(sphere_pixels, 1000);
  EXPECT_EQ(attached_wrong, 0);
  EXPECT_LE(cast_on_sphere, sphere_pixels / 100);
  EXPECT_EQ(ground_wrong, 0);
  EXPECT_GT(ground_cast, 200);
}

// Stray light and the one-bounce term keep a cast shadow above black, but well
// below the lit ground.
TEST(Optics, ShadowsAreNotBlack) {
  RenderSetup setup = small_setup();
  setup.lamps = {lamp_at(270.0, 45.0)};
  setup.optics.stray_light = 0.02;
  setup.optics.interreflection = 1.0;
  const Renderer renderer(
      testing::scene_with({Box{{{0.0, 0.0}, 0.0}, {40.0, 40.0}, 25.0}, Combine::Max, {}}), setup);
  const cv::Mat& image = renderer.radiance(0);
  const int row = 120;
  const int shadow_col = static_cast<int>(setup.camera.project({32.0, 0.0, 0.0}).x);
  const float shadow = image.at<float>(row, shadow_col);
  const float lit = image.at<float>(row, 310);
  ASSERT_NE(renderer.shading(0).cast.at<std::uint8_t>(row, shadow_col), 0);
  EXPECT_GT(shadow, 0.02F * lit);
  EXPECT_LT(shadow, 0.3F * lit);
}

// The lens's natural fall-off: cos^4 of the angle off the axis at full strength.
TEST(Optics, VignettingFollowsCosFourth) {
  RenderSetup setup = small_setup();
  setup.lamps = {lamp_at(0.0, 90.0, 1e6)};  // far overhead: even light
  const cv::Mat flat = Renderer(white_reference_scene(), setup).radiance(0).clone();
  setup.optics.vignetting = 1.0;
  const cv::Mat vignetted = Renderer(white_reference_scene(), setup).radiance(0);
  const cv::Vec3d corner_ray = setup.camera.ray(0, 0);
  const double cos2 = 1.0 / corner_ray.dot(corner_ray);
  EXPECT_NEAR(vignetted.at<float>(0, 0) / flat.at<float>(0, 0), cos2 * cos2, 1e-5);
  EXPECT_NEAR(vignetted.at<float>(120, 160) / flat.at<float>(120, 160), 1.0, 1e-4);
}

// A tall box leans outward in the image: its top is seen farther from the centre.
TEST(Optics, PerspectiveMakesTallBoxesLean) {
  const RenderSetup setup = small_setup();
  const Renderer renderer(
      testing::scene_with({Box{{{100.0, 0.0}, 0.0}, {20.0, 20.0}, 25.0}, Combine::Max, {}}), setup);
  const cv::Mat& height = ground_truth(renderer).height_mm;
  int last_top_col = 0;
  for (int col = 0; col < 320; ++col) {
    last_top_col = height.at<float>(120, col) > 12.5F ? col : last_top_col;
  }
  const double top_edge = setup.camera.project({110.0, 0.0, 25.0}).x;
  const double base_edge = setup.camera.project({110.0, 0.0, 0.0}).x;
  EXPECT_GT(top_edge - base_edge, 2.0);
  EXPECT_NEAR(last_top_col, top_edge, 1.0);
}

}  // namespace
}  // namespace horizon::sim
