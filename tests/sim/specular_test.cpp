// Specular surfaces on the bench: a polished metal's highlight sits at the
// mirror point of the lamp and moves with it; a matte print has none.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "horizon/sim/renderer.hpp"
#include "sim_test_support.hpp"

namespace horizon::sim {
namespace {

using testing::lamp_at;
using testing::scene_with;
using testing::small_setup;

const Material kPolishedMetal{0.2, 1.0, 0.04};

Solid metal(Shape shape, std::optional<Material> material = kPolishedMetal) {
  Solid solid{std::move(shape), Combine::Max, 0.8};
  solid.material = material;
  return solid;
}

// The world point of the brightest specular pixel.
cv::Point3d highlight(const Renderer& renderer, const SimLamp& lamp) {
  const LampShading shading = renderer.shade(lamp);
  EXPECT_FALSE(shading.specular.empty());
  cv::Point at;
  cv::minMaxLoc(shading.specular, nullptr, nullptr, nullptr, &at);
  const cv::Vec3f p = renderer.surface().point_mm.at<cv::Vec3f>(at);
  return {p[0], p[1], p[2]};
}

// Where a plane z = h mirrors a lamp into the pinhole at height H.
cv::Point2d mirror_point(const cv::Vec3d& lamp, double h, double camera_height) {
  const double t = (camera_height - h) / ((camera_height - h) + (lamp[2] - h));
  return {lamp[0] * t, lamp[1] * t};
}

TEST(Specular, FlatMetalHighlightIsAtTheMirrorPointAndMovesWithTheLamp) {
  const RenderSetup setup = small_setup();
  const Renderer renderer(scene_with(metal(Box{{{0, 0}, 0}, {420, 320}, 1.0})), setup);
  for (const double azimuth : {90.0, 270.0, 0.0}) {
    const SimLamp lamp = lamp_at(azimuth, 70.0);
    const cv::Point3d seen = highlight(renderer, lamp);
    const cv::Point2d expected = mirror_point(lamp.position_mm, 1.0, setup.camera.height_mm);
    RecordProperty("flat_az" + std::to_string(static_cast<int>(azimuth)),
                   cv::format("seen (%.2f, %.2f) mirror (%.2f, %.2f)", seen.x, seen.y, expected.x,
                              expected.y));
    // Within one pixel (1.37 mm at 320 x 240): the lobe's peak, times the
    // cosine and inverse-square law, sits at the mirror point to a fraction of it.
    EXPECT_NEAR(seen.x, expected.x, 1.4) << "azimuth " << azimuth;
    EXPECT_NEAR(seen.y, expected.y, 1.4) << "azimuth " << azimuth;
  }
}

// On a sphere the highlight is where the normal halves the lamp and the eye.
cv::Point3d sphere_mirror_point(double radius, const cv::Vec3d& to_lamp, const cv::Vec3d& eye) {
  cv::Vec3d n(0, 0, 1);
  for (int i = 0; i < 50; ++i) {
    const cv::Vec3d p = radius * n;
    n = cv::normalize(cv::normalize(to_lamp) + cv::normalize(eye - p));
  }
  const cv::Vec3d p = radius * n;
  return {p[0], p[1], p[2]};
}

TEST(Specular, CurvedMetalHighlightFollowsTheLamp) {
  const RenderSetup setup = small_setup();
  const double radius = 40.0;
  const Renderer renderer(scene_with(metal(Hemisphere{{{0, 0}, 0}, radius})), setup);
  const cv::Vec3d eye(0, 0, setup.camera.height_mm);
  for (const double azimuth : {45.0, 135.0, 270.0}) {
    const SimLamp lamp = lamp_at(azimuth, 45.0, 1e6);  // directional
    const cv::Point3d seen = highlight(renderer, lamp);
    const cv::Point3d expected = sphere_mirror_point(radius, lamp.position_mm, eye);
    RecordProperty("sphere_az" + std::to_string(static_cast<int>(azimuth)),
                   cv::format("seen (%.2f, %.2f) mirror (%.2f, %.2f)", seen.x, seen.y, expected.x,
                              expected.y));
    EXPECT_NEAR(seen.x, expected.x, 1.4) << "azimuth " << azimuth;
    EXPECT_NEAR(seen.y, expected.y, 1.4) << "azimuth " << azimuth;
  }
}

TEST(Specular, TheHighlightOutshinesTheDiffuseMetal) {
  const RenderSetup setup = small_setup();
  const Renderer renderer(
      scene_with(metal(Box{{{0, 0}, 0}, {420, 320}, 1.0}, Material{0.2, 0.7, 0.04})), setup);
  const SimLamp lamp = lamp_at(90.0, 70.0);
  const LampShading shading = renderer.shade(lamp);
  double peak = 0.0;
  cv::Point at;
  cv::minMaxLoc(shading.specular, nullptr, &peak, nullptr, &at);
  const double diffuse = renderer.surface().albedo.at<float>(at) * shading.irradiance.at<float>(at);
  EXPECT_NEAR(renderer.surface().albedo.at<float>(at), 0.3 * 0.8, 1e-6);  // (1 - m) albedo
  EXPECT_GT(peak, 10.0 * diffuse);
  // Away from the mirror direction the lobe is gone (here 20 degrees off it).
  EXPECT_LT(shading.specular.at<float>(120, 20), 1e-3 * peak);
}

TEST(Specular, MatteSurfacesHaveNoLobe) {
  const RenderSetup setup = small_setup();
  Scene scene = scene_with({Box{{{0, 0}, 0}, {420, 320}, 1.0}, Combine::Max, 0.8});
  scene.prints.push_back(Checker{{-100, -80, 200, 160}, 20.0, 0.1, 0.85});
  const Renderer renderer(scene, setup);
  const SimLamp lamp = lamp_at(90.0, 70.0);
  const LampShading shading = renderer.shade(lamp);
  EXPECT_TRUE(shading.specular.empty());
  EXPECT_TRUE(renderer.surface().lobe.empty());
  // Radiance is exactly albedo x irradiance: nothing at the mirror point.
  const cv::Mat radiance = renderer.render(lamp);
  const cv::Mat lambert = renderer.surface().albedo.mul(shading.irradiance);
  EXPECT_EQ(cv::norm(radiance, lambert, cv::NORM_INF), 0.0);
}

TEST(Specular, RougherMetalSpreadsItsHighlight) {
  const RenderSetup setup = small_setup();
  const SimLamp lamp = lamp_at(90.0, 70.0);
  const auto lit_area = [&](double roughness) {
    const Renderer renderer(
        scene_with(metal(Box{{{0, 0}, 0}, {420, 320}, 1.0}, Material{roughness, 1.0, 0.04})),
        setup);
    const cv::Mat specular = renderer.shade(lamp).specular;
    double peak = 0.0;
    cv::minMaxLoc(specular, nullptr, &peak);
    return cv::countNonZero(specular > 0.5 * peak);
  };
  const int polished = lit_area(0.15);
  const int brushed = lit_area(0.4);
  EXPECT_GT(polished, 0);
  EXPECT_GT(brushed, 4 * polished);
}

}  // namespace
}  // namespace horizon::sim
