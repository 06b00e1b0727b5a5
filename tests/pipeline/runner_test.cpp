#include "horizon/pipeline/runner.hpp"

#include <gtest/gtest.h>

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
  ASSERT_EQ(result.horizons.size(), 8u);
  EXPECT_EQ(result.horizons[6].name, "W");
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
  ASSERT_EQ(maps.directions.size(), 8u);
  EXPECT_EQ(maps.directions[1].name, "NE");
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

}  // namespace
}  // namespace horizon::pipeline
