#include "horizon/pipeline/runner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "analytic_bench.hpp"

namespace horizon::pipeline {
namespace {

double max_angle_error(const NormalMaps& maps, const testing::AnalyticScene& scene) {
  double worst = 0.0;
  for (int row = 0; row < scene.albedo.rows; ++row) {
    for (int col = 0; col < scene.albedo.cols; ++col) {
      if (!maps.valid.at<uchar>(row, col))
        return 180.0;
      worst = std::max(worst, testing::angle_deg(maps.normals.at<cv::Vec3f>(row, col),
                                                 scene.normals.at<cv::Vec3f>(row, col)));
    }
  }
  return worst;
}

TEST(Runner, ProcessesAStoredSessionEndToEnd) {
  const cv::Size size(120, 90);
  const Session session = testing::bump_session(size);
  std::vector<std::string> stages;
  const PipelineResult result = run_pipeline(
      session, {}, [&](std::string_view stage, double) { stages.emplace_back(stage); });
  const std::vector<std::string> expected{"geometry", "reference", "normals", "shadows",
                                          "ridges",   "horizon",   "done"};
  EXPECT_EQ(stages, expected);
  ASSERT_EQ(result.timings.size(), 6u);
  EXPECT_EQ(result.timings[2].stage, "normals");
  EXPECT_EQ(result.lamp_names.front(), "N");
  EXPECT_EQ(result.corrected.size(), 8u);
  EXPECT_EQ(result.shadows.size(), 8u);
  EXPECT_EQ(result.ridges.size(), 8u);
  ASSERT_EQ(result.horizons.size(), 16u);  // the height field's compass points
  EXPECT_EQ(result.horizons[12].name, "W");
  EXPECT_FALSE(result.height.height_mm.empty());
  // The bump casts no shadow in this closed-form rendering (it has none), so
  // nothing on the plane around it may be given a horizon above the lamps'.
  for (const HorizonMap& map : result.horizons) {
    double highest = 0.0;
    cv::minMaxLoc(map.elevation_deg, nullptr, &highest);
    EXPECT_LT(highest, 90.0);
  }
  const auto scene = testing::bump_scene(size, testing::test_homography(size));
  // 16-bit quantisation of the stored images is the only error left.
  EXPECT_LT(max_angle_error(result.normals, scene), 0.2);
}

TEST(Runner, MapsCarryTheSessionAndParameters) {
  const Session session = testing::bump_session({40, 30});
  const PipelineParams params;
  const PipelineResult result = run_pipeline(session, params);
  const Maps maps = to_maps(result, session, params, "abc123");
  EXPECT_EQ(maps.width, 40);
  EXPECT_EQ(maps.height, 30);
  EXPECT_EQ(maps.session_id, "analytic-bump");
  EXPECT_EQ(maps.session_sha256, "abc123");
  EXPECT_EQ(maps.pipeline_parameters["normals"]["min_lamps"], 3);
  EXPECT_EQ(maps.pipeline_parameters["horizon"]["rule"], "highest_ridge");
  EXPECT_EQ(maps.pipeline_parameters["ridges"]["aperture_beta_deg"], 25.0);
  EXPECT_EQ(maps.pipeline_parameters["horizon"]["method"], "height_field");
  // The height field's 16 compass points from N, the standard eight among them.
  ASSERT_EQ(maps.directions.size(), 16u);
  EXPECT_EQ(maps.directions[1].name, "NNE");
  EXPECT_EQ(maps.directions[1].azimuth_deg, 22.5);
  EXPECT_EQ(maps.directions[2].name, "NE");
}

void expect_error(const Session& session, const std::string& expected) {
  try {
    run_pipeline(session);
    FAIL() << "expected PipelineError containing: " << expected;
  } catch (const PipelineError& error) {
    EXPECT_NE(std::string(error.what()).find(expected), std::string::npos) << error.what();
  }
}

TEST(Runner, MissingGeometryIsAClearError) {
  Session session = testing::bump_session({40, 30});
  session.manifest.geometry = {};
  expect_error(session, "session.json has no geometry");
}

TEST(Runner, MissingCheckerboardImageIsAClearError) {
  Session session = testing::bump_session({40, 30});
  session.manifest.geometry = {};
  session.manifest.geometry.checkerboard = CheckerboardGeometry{"checkerboard.png", 9, 6, 5.0, ""};
  expect_error(session, "no checkerboard image (checkerboard.png)");
}

TEST(Runner, BoardNotFoundIsAClearError) {
  Session session = testing::bump_session({40, 30});
  session.manifest.geometry = {};
  session.manifest.geometry.checkerboard = CheckerboardGeometry{"checkerboard.png", 9, 6, 5.0, ""};
  session.images.checkerboard = cv::Mat(30, 40, CV_16UC1, cv::Scalar(1000));
  expect_error(session, "geometry: checkerboard with 9x6 inner corners not found");
}

TEST(Runner, AllDarkReferenceNamesTheLamp) {
  Session session = testing::bump_session({40, 30});
  session.images.white["SE"].setTo(0);
  expect_error(session, "lamp SE: the white reference is black");
}

TEST(Runner, MissingTargetNamesTheLamp) {
  Session session = testing::bump_session({40, 30});
  session.images.target.erase("W");
  expect_error(session, "no target image for lamp W");
}

// The bump session as an import with --pick all writes a dome's capture:
// every lamp renamed (L01 ... in a shuffled order), and `extra` more lamps at
// azimuths between the compass ones, in a horizon-session/2 manifest.
Session dome_session(cv::Size size, int extra) {
  Session session = testing::bump_session(size);
  const cv::Matx33d h = testing::test_homography(size);
  const testing::AnalyticScene scene = testing::bump_scene(size, h);
  const testing::AnalyticScene white = testing::flat_white_scene(size);
  const std::vector<std::string> shuffled{"L05", "L02", "L08", "L01", "L07", "L03", "L06", "L04"};
  SessionManifest& manifest = session.manifest;
  SessionImages renamed;
  for (size_t k = 0; k < manifest.lamps.size(); ++k) {
    SessionLamp& lamp = manifest.lamps[k];
    renamed.target[shuffled[k]] = session.images.target.at(lamp.name);
    renamed.white[shuffled[k]] = session.images.white.at(lamp.name);
    lamp.name = shuffled[k];
  }
  for (int i = 0; i < extra; ++i) {
    const double azimuth = (22.5 + 45.0 * i) * CV_PI / 180.0, elevation = 35.0 * CV_PI / 180.0;
    const cv::Vec3d position =
        600.0 * cv::Vec3d(std::sin(azimuth) * std::cos(elevation),
                          std::cos(azimuth) * std::cos(elevation), std::sin(elevation));
    const std::string name = "L" + std::to_string(9 + i);
    manifest.lamps.push_back({name, position, nlohmann::json::object()});
    renamed.target[name] = testing::render(scene, position, h);
    renamed.white[name] = testing::render(white, position, h);
  }
  manifest.format = kSessionFormatV2;
  renamed.dark = session.images.dark;
  renamed.checkerboard = session.images.checkerboard;
  session.images = renamed;
  return session;
}

TEST(Runner, ADomesLampsArePickedByPositionAndEveryOneIsUsed) {
  const cv::Size size(120, 90);
  // The ridges method: the closed-form bump casts no shadow (a real 53-degree
  // flank would), so its maps stay below the lamps where the height field's,
  // exact for the bump's true relief, rise with its flanks.
  PipelineParams params;
  params.horizon.method = HorizonParams::Method::ridges;
  const PipelineResult result = run_pipeline(dome_session(size, 4), params);
  // The eight nearest the compass, in the order N, NE, ... NW, whatever their names.
  const std::vector<std::string> compass{"L05", "L02", "L08", "L01", "L07", "L03", "L06", "L04"};
  EXPECT_EQ(result.lamp_names, compass);
  EXPECT_EQ(result.extra_lamp_names, (std::vector<std::string>{"L9", "L10", "L11", "L12"}));
  EXPECT_EQ(result.corrected.size(), 8u);
  ASSERT_EQ(result.extra_shadows.size(), 4u);
  EXPECT_EQ(result.extra_corrected.size(), 4u);
  ASSERT_EQ(result.horizons.size(), 8u);
  // The normals are the eight's, as exact as in the compass session.
  const auto scene = testing::bump_scene(size, testing::test_homography(size));
  EXPECT_LT(max_angle_error(result.normals, scene), 0.2);
  // The bump casts no shadow here: the extra lamps see none either, and the
  // agreement with them leaves every horizon below the lamps.
  for (const LampShadows& extra : result.extra_shadows)
    EXPECT_EQ(cv::countNonZero(extra.cast), 0);
  for (const HorizonMap& map : result.horizons) {
    double highest = 0.0;
    cv::minMaxLoc(map.elevation_deg, nullptr, &highest);
    EXPECT_LT(highest, 35.0);
  }
}

TEST(Runner, FewerThanEightLampsWithoutCompassNamesAreRefused) {
  Session session = dome_session({40, 30}, 0);
  session.manifest.lamps.pop_back();
  expect_error(session, "session.json has 7 lamps: the pipeline needs one near each of the eight");
}

}  // namespace
}  // namespace horizon::pipeline
