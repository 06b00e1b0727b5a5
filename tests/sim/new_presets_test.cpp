// The issue-15 presets load, render and carry ground truth: coin-on-foam,
// textile and inscription, each framed by its own view.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "horizon/sim/ground_truth.hpp"
#include "horizon/sim/renderer.hpp"
#include "sim_test_support.hpp"

namespace horizon::sim {
namespace {

// The preset's own view at 200 x 150, as the sim rig frames it (600 mm up).
RenderSetup framed(const Scene& scene) {
  RenderSetup setup = testing::small_setup(200, 150);
  const double view = scene.view_width_mm.value_or(437.0);
  setup.camera.fov_deg =
      2.0 * std::atan(0.5 * view / setup.camera.height_mm) * 180.0 / std::numbers::pi;
  return setup;
}

struct Rendered {
  GroundTruth truth;
  double height_max;
  double height_min;
  double specular_peak;  // under a lamp at 45 degrees from the east
};

Rendered render_preset(const std::string& name) {
  const Scene scene = preset_scene(name);
  const RenderSetup setup = framed(scene);
  EXPECT_TRUE(scene_fits_view(scene, setup.camera)) << name;
  const Renderer renderer(scene, setup);
  Rendered out{ground_truth(renderer), 0.0, 0.0, 0.0};
  cv::minMaxLoc(out.truth.height_mm, &out.height_min, &out.height_max);
  const LampShading shading = renderer.shade(testing::lamp_at(90.0, 45.0, 500.0));
  if (!shading.specular.empty()) {
    cv::minMaxLoc(shading.specular, nullptr, &out.specular_peak);
  }
  return out;
}

void expect_complete(const GroundTruth& truth, const std::string& name) {
  EXPECT_EQ(truth.width, 200) << name;
  EXPECT_EQ(truth.lamps.size(), 8U) << name;
  for (const TrueHorizon& horizon : truth.horizons) {
    double low = 0.0;
    double high = 0.0;
    cv::minMaxLoc(horizon.elevation_deg, &low, &high);
    EXPECT_GE(low, 0.0) << name;
    EXPECT_LE(high, 90.0) << name;
    EXPECT_GT(high, 1.0) << name << " " << horizon.name;  // relief everywhere
  }
  EXPECT_TRUE(cv::checkRange(truth.normals)) << name;
  EXPECT_TRUE(cv::checkRange(truth.albedo)) << name;
}

TEST(NewPresets, AreListedAndFramedByTheirOwnView) {
  const std::vector<std::string> names = preset_names();
  for (const char* name : {"coin-on-foam", "textile", "inscription"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
    EXPECT_TRUE(preset_scene(name).view_width_mm.has_value()) << name;
  }
  EXPECT_DOUBLE_EQ(*preset_scene("coin-on-foam").view_width_mm, 60.0);
  // The old presets keep the rig's view.
  EXPECT_FALSE(preset_scene("small-objects").view_width_mm.has_value());
}

TEST(NewPresets, CoinOnFoamIsATwoEuroCoinOfPolishedMetal) {
  const Scene scene = preset_scene("coin-on-foam");
  // Cells of 0.02 mm, finer than the 0.3 mm bevel.
  const HeightField field = rasterize(scene, GridSpec{{-30.0, -22.5, 60.0, 45.0}, 0.02});
  // 25.75 mm across, 2.2 mm at the rim, bevelled at 45 degrees to 1.9 at the edge.
  EXPECT_NEAR(field.height_at(2.0 + 12.0, 1.5), 2.2, 1e-4);           // on the rim
  EXPECT_NEAR(field.height_at(2.0 + 12.875 - 0.1, 1.5), 2.0, 0.011);  // on the bevel
  EXPECT_LT(std::abs(field.height_at(2.0 + 13.2, 1.5)), 0.6);         // the foam beside it
  EXPECT_GT(field.lobe_at(2.0, 1.5).f0, 0.5F);                        // metal
  EXPECT_EQ(field.lobe_at(-25.0, -18.0).f0, 0.0F);                    // matte foam
  const Rendered coin = render_preset("coin-on-foam");
  expect_complete(coin.truth, "coin-on-foam");
  EXPECT_NEAR(coin.height_max, 2.2, 0.01);
  EXPECT_LT(coin.height_min, -0.1);  // the foam's pores
  EXPECT_GT(coin.specular_peak, 1.0);
  // Ground truth albedo is the diffuse part: (1 - 0.7) x 0.8 on the coin.
  EXPECT_NEAR(coin.truth.albedo.at<float>(75, 100), 0.24, 0.03);
}

TEST(NewPresets, TextileIsWovenWithFibresAndSheen) {
  const Rendered cloth = render_preset("textile");
  expect_complete(cloth.truth, "textile");
  EXPECT_GT(cloth.height_max, 0.35);  // a crossing plus a fibre lying on it
  EXPECT_LT(cloth.height_max, 0.6);
  EXPECT_GT(cloth.specular_peak, 0.0);
}

TEST(NewPresets, InscriptionIsCarvedIntoRoughStone) {
  const Scene scene = preset_scene("inscription");
  const RenderSetup setup = framed(scene);
  const HeightField field = rasterize(scene, grid_for(scene, setup.camera, 2.0));
  EXPECT_LT(field.min_height(), -1.4F);  // the cut, 1.5 mm deep, on stone relief
  const Rendered stone = render_preset("inscription");
  expect_complete(stone.truth, "inscription");
  EXPECT_LT(stone.height_min, -1.2);
}

}  // namespace
}  // namespace horizon::sim

namespace horizon::sim {
namespace {

std::string scene_error(const std::string& json) {
  try {
    parse_scene(json, "test");
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "accepted";
}

TEST(NewSceneKeys, ReadWithTheirJsonPathsInErrors) {
  const Scene scene = parse_scene(R"({
    "view_width_mm": 60, "background_material": {"roughness": 0.9},
    "prints": [{"type": "noise", "region_mm": [-30, -20, 60, 40], "mean": 0.5, "rms": 0.04}],
    "solids": [
      {"type": "ground", "kind": "felt", "region_mm": [-30, -20, 60, 40], "pit_depth_mm": [0.1, 0.2]},
      {"type": "coin", "center_mm": [1, 2], "albedo": 0.8,
       "material": {"roughness": 0.3, "metalness": 0.7, "base_reflectance": 0.04}},
      {"type": "weave", "region_mm": [-5, -5, 10, 10], "pitch_mm": 1.2},
      {"type": "engraving", "text": "AB", "letter_mm": 8}]})",
                                  "test");
  EXPECT_DOUBLE_EQ(*scene.view_width_mm, 60.0);
  EXPECT_DOUBLE_EQ(scene.background_material->roughness, 0.9);
  EXPECT_DOUBLE_EQ(scene.background_material->base_reflectance, 0.04);
  ASSERT_EQ(scene.solids.size(), 4U);
  EXPECT_EQ(std::get<Ground>(scene.solids[0].shape).pit_depth_mm, cv::Vec2d(0.1, 0.2));
  EXPECT_EQ(scene.solids[0].combine, Combine::Add);
  EXPECT_DOUBLE_EQ(scene.solids[1].material->metalness, 0.7);
  EXPECT_EQ(scene.solids[1].combine, Combine::Max);
  EXPECT_EQ(std::get<Engraving>(scene.solids[3].shape).text, "AB");
  EXPECT_EQ(scene_error(R"({"solids": [{"type": "box", "size_mm": [1, 1], "height_mm": 1,
                                        "material": {"roughness": 1.5}}]})"),
            "scene.solids[0].material.roughness: must be between 0 and 1");
  EXPECT_EQ(
      scene_error(R"({"solids": [{"type": "box", "size_mm": [1, 1], "height_mm": 1,
                                        "material": {"metalness": 1}}]})"),
      "scene.solids[0].material.metalness: a metal needs the solid's \"albedo\" (its colour)");
  EXPECT_EQ(
      scene_error(R"({"solids": [{"type": "ground", "kind": "sand", "region_mm": [0, 0, 1, 1]}]})"),
      "scene.solids[0].kind: unknown ground kind 'sand' (known: foam, felt, paper, stone)");
  EXPECT_EQ(scene_error(R"({"background_material": {"metalness": "yes"}})"),
            "scene.background_material.metalness: expected a number");
  EXPECT_EQ(scene_error(R"({"solids": [{"type": "ground", "region_mm": [0, 0, 1, 1],
                                        "pit_radius_mm": [0.3, 0.1]}]})"),
            "scene.solids[0].pit_radius_mm: expected [min, max] with 0 <= min <= max");
}

}  // namespace
}  // namespace horizon::sim
