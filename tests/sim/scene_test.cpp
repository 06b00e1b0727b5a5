// Scenes: primitives land where and as high as described; JSON files; presets.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "scratch_dir.hpp"
#include "sim_test_support.hpp"

namespace horizon::sim {
namespace {

const GridSpec kGrid{{-60.0, -60.0, 120.0, 120.0}, 0.25};

HeightField raster_of(Solid solid) {
  return rasterize(testing::scene_with(std::move(solid)), kGrid);
}

TEST(Scene, PrimitivesHaveTheirHeights) {
  const HeightField box =
      raster_of({Box{{{10.0, 5.0}, 30.0}, {20.0, 10.0}, 7.5}, Combine::Max, 0.3});
  EXPECT_FLOAT_EQ(box.height_at(10.0, 5.0), 7.5F);
  EXPECT_FLOAT_EQ(box.albedo_at(10.0, 5.0), 0.3F);
  EXPECT_FLOAT_EQ(box.height_at(25.0, 5.0), 0.0F);
  const HeightField ring = raster_of({Ring{{{0.0, 0.0}, 0.0}, 14.0, 6.0, 2.0}, Combine::Max, {}});
  EXPECT_FLOAT_EQ(ring.height_at(0.0, 0.0), 0.0F);  // the hole
  EXPECT_FLOAT_EQ(ring.height_at(10.0, 0.0), 2.0F);
  const HeightField tube =
      raster_of({Tube{{{-30.0, 0.0}, {30.0, 0.0}}, false, 1.5}, Combine::Max, {}});
  EXPECT_NEAR(tube.height_at(0.0, 0.0), 3.0F, 0.01);  // a 3 mm string lying on the table
  const HeightField pit = raster_of({Pit{{{0.0, 0.0}, 0.0}, 3.0, 2.0}, Combine::Add, {}});
  EXPECT_FLOAT_EQ(pit.height_at(0.0, 0.0), -2.0F);
  EXPECT_FLOAT_EQ(pit.min_height(), -2.0F);
  const HeightField groove =
      raster_of({Groove{{{0.0, 0.0}, 90.0}, 50.0, 4.0, 2.0}, Combine::Add, {}});
  EXPECT_NEAR(groove.height_at(0.0, 20.0), -2.0F, 0.05);  // turned to run along y
  const HeightField layers = raster_of(
      {Layers{{{0.0, 0.0}, 0.0}, {40.0, 30.0}, 4, 0.5, {2.0, 0.0}, 0.0}, Combine::Max, {}});
  EXPECT_FLOAT_EQ(layers.height_at(5.0, 0.0), 2.0F);
  EXPECT_FLOAT_EQ(layers.height_at(-19.0, 0.0), 0.5F);
}

TEST(Scene, NoiseHasItsRmsAndIsReproducible) {
  const Noise noise{{-50.0, -50.0, 100.0, 100.0}, 1.0, 12.0, 4};
  const HeightField a = raster_of({noise, Combine::Add, {}});
  const HeightField b = raster_of({noise, Combine::Add, {}});
  const cv::Mat inside = a.height()(cv::Rect(60, 60, 360, 360));
  cv::Scalar mean, stddev;
  cv::meanStdDev(inside, mean, stddev);
  EXPECT_NEAR(stddev[0], 1.0, 0.1);
  EXPECT_EQ(cv::norm(a.height(), b.height(), cv::NORM_INF), 0.0);
}

TEST(Scene, JsonDescribesEveryPrimitive) {
  const auto json = nlohmann::json::parse(R"({
    "name": "desk", "extent_mm": [200, 150], "background_albedo": 0.7,
    "prints": [{"type": "checker", "region_mm": [-50, -50, 100, 100], "square_mm": 10},
               {"type": "stripes", "region_mm": [-90, -70, 30, 30], "period_mm": 5},
               {"type": "text", "region_mm": [50, 40, 40, 20]}],
    "solids": [{"type": "box", "center_mm": [0, 0], "size_mm": [10, 10], "height_mm": 5, "albedo": 0.5},
               {"type": "cylinder", "center_mm": [30, 0], "radius_mm": 4, "height_mm": 3},
               {"type": "ring", "center_mm": [-30, 0], "outer_radius_mm": 8, "inner_radius_mm": 3, "thickness_mm": 1},
               {"type": "tube", "path_mm": [[0, 30], [20, 40], [40, 30]], "radius_mm": 1},
               {"type": "layers", "center_mm": [0, -40], "size_mm": [20, 15], "count": 2},
               {"type": "hemisphere", "center_mm": [60, -30], "radius_mm": 5},
               {"type": "bump", "center_mm": [-60, 30], "amplitude_mm": 2, "sigma_mm": 4},
               {"type": "groove", "center_mm": [0, 60], "length_mm": 40, "width_mm": 3, "depth_mm": 1},
               {"type": "pit", "center_mm": [-60, -40], "radius_mm": 2, "depth_mm": 1},
               {"type": "noise", "region_mm": [-100, -75, 200, 150], "rms_mm": 0.1, "wavelength_mm": 8}]
  })");
  const Scene scene = scene_from_json(json);
  EXPECT_EQ(scene.prints.size(), 3U);
  ASSERT_EQ(scene.solids.size(), 10U);
  EXPECT_EQ(scene.solids[6].combine, Combine::Add);  // relief adds by default
  EXPECT_EQ(scene.solids[0].combine, Combine::Max);
  const HeightField field = rasterize(scene, {{-100.0, -75.0, 200.0, 150.0}, 0.5});
  EXPECT_NEAR(field.height_at(0.0, 0.0), 5.0, 0.5);
  EXPECT_NEAR(field.albedo_at(0.0, 0.0), 0.5, 1e-6);
}

TEST(Scene, JsonErrorsNameThePath) {
  const auto json = nlohmann::json::parse(R"({"solids": [{"type": "box", "size_mm": [1, 2]}]})");
  try {
    scene_from_json(json);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("solids[0].height_mm"), std::string::npos)
        << error.what();
  }
  EXPECT_THROW(preset_scene("no-such-scene"), std::invalid_argument);
}

// An integer beyond an int wrapped silently: 4294967299 layers were 3.
TEST(Scene, AnIntegerBeyondAnIntIsRefused) {
  const auto json = nlohmann::json::parse(
      R"({"solids": [{"type": "layers", "size_mm": [10, 20], "count": 4294967299}]})");
  try {
    scene_from_json(json);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& error) {
    EXPECT_EQ(std::string(error.what()),
              "scene.solids[0].count: expected an integer from -2147483648 to 2147483647, got "
              "4294967299");
  }
}

TEST(Scene, HeightPngWithScale) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("horizon-sim-png-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  cv::Mat png(40, 60, CV_16UC1, cv::Scalar(1000));
  png(cv::Rect(0, 0, 30, 40)).setTo(3000);  // west half higher
  cv::imwrite((dir / "h.png").string(), png);
  std::ofstream(dir / "scene.json")
      << R"({"height_image": {"file": "h.png", "mm_per_unit": 0.001, "offset_mm": -1.0, "pixel_mm": 1.0}})";
  const Scene scene = load_scene((dir / "scene.json").string());
  const HeightField field = rasterize(scene, kGrid);
  EXPECT_NEAR(field.height_at(-15.0, 0.0), 2.0, 1e-4);
  EXPECT_NEAR(field.height_at(15.0, 0.0), 0.0, 1e-4);
  std::filesystem::remove_all(dir);
}

std::string load_error(const std::filesystem::path& file) {
  try {
    load_scene(file.string());
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "(loaded)";
}

// Nesting 100,000 deep and 1e309 in a scene file (issue 14, defects 4 and 5).
TEST(Scene, HostileSceneFilesAreRefusedWithTheirPlace) {
  const horizon::testing::ScratchDir dir("horizon-sim-hostile");
  std::ofstream(dir / "deep.json") << R"({"solids": [{"type": "box", "size_mm": )"
                                   << std::string(100000, '[') << std::string(100000, ']') << "}]}";
  std::ofstream(dir / "huge.json") << R"({"background_albedo": 1e309})";
  EXPECT_EQ(load_error(dir / "deep.json"),
            (dir / "deep.json").string() +
                ": invalid JSON at line 1, column 101: arrays and objects nested deeper than "
                "64 levels");
  EXPECT_EQ(load_error(dir / "huge.json"),
            (dir / "huge.json").string() +
                ": invalid JSON at line 1, column 23: the number 1e309 is too large (numbers "
                "must lie between -1.8e308 and 1.8e308)");
}

// A scene may come from an API request (POST /sim/scene): a height image that
// is a device or a pipe, which could block the reader, is refused unread.
TEST(Scene, AHeightImageMustBeARegularFile) {
  const horizon::testing::ScratchDir dir("horizon-sim-device");
  std::ofstream(dir / "scene.json")
      << R"({"height_image": {"file": "/dev/zero", "mm_per_unit": 1, "pixel_mm": 1}})";
  EXPECT_EQ(load_error(dir / "scene.json"),
            "scene.height_image.file: cannot read height image /dev/zero: not a regular file");
  std::ofstream(dir / "missing.json")
      << R"({"height_image": {"file": "relief.png", "mm_per_unit": 1, "pixel_mm": 1}})";
  EXPECT_EQ(load_error(dir / "missing.json"), "scene.height_image.file: cannot read height image " +
                                                  (dir / "relief.png").string() + ": no such file");
}

TEST(Scene, EveryPresetFitsTheDefaultView) {
  const PinholeCamera camera;
  for (const std::string& name : preset_names()) {
    EXPECT_TRUE(scene_fits_view(preset_scene(name), camera)) << name;
  }
  const Scene board = checkerboard_scene({9, 6, 30.0});
  EXPECT_TRUE(scene_fits_view(board, camera));
}

TEST(Scene, PresetsHaveThePapersObjects) {
  const RenderSetup setup = testing::small_setup();
  const auto field_of = [&](const std::string& name) {
    const Scene scene = preset_scene(name);
    return rasterize(scene, grid_for(scene, setup.camera, 2.0));
  };
  EXPECT_NEAR(field_of("tall-boxes").max_height(), 25.0F, 1e-4);
  EXPECT_NEAR(field_of("small-objects").max_height(), 7.5F, 1e-4);
  const HeightField grooves = field_of("grooves");
  EXPECT_NEAR(grooves.height_at(-80.0, 0.0), 12.0, 1e-4);  // the upper raised area
  EXPECT_NEAR(grooves.height_at(30.0, 0.0), 6.0, 1e-4);    // the lower one
  EXPECT_NEAR(grooves.height_at(-10.0, 0.0), 0.0, 1e-4);   // the indentation between
  const HeightField plaster = field_of("plaster");
  EXPECT_GT(plaster.max_height() - plaster.min_height(), 3.0F);
  EXPECT_EQ(field_of("white-reference").max_height(), 0.0F);
}

}  // namespace
}  // namespace horizon::sim
