#include "horizon/pipeline/horizon.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "horizon/pipeline/geometry.hpp"
#include "ridge_scenes.hpp"

namespace horizon::pipeline {
namespace {

using testing::kRidgeSize;
constexpr double kDeg = 180.0 / CV_PI;
constexpr int kColumn = 160;

std::vector<cv::Vec3d> far_lamps() {
  std::vector<cv::Vec3d> lamps;
  for (int k = 0; k < 8; ++k) {
    const double a = 45.0 * k / kDeg;
    lamps.emplace_back(1e7 * std::sin(a), 1e7 * std::cos(a), 1e7);
  }
  return lamps;
}

LampRidges no_ridges() {
  return {cv::Mat::zeros(kRidgeSize, CV_8UC1),
          cv::Mat::zeros(kRidgeSize, CV_32FC1),
          cv::Mat::zeros(kRidgeSize, CV_32FC2),
          cv::Mat::zeros(kRidgeSize, CV_32FC2),
          0,
          0};
}

// A ridge pixel by hand, its occluding point half a pixel north of its centre.
void put_ridge(LampRidges& ridges, int row, int col, float height_mm) {
  const cv::Point2d p = pixel_to_world(testing::ridge_homography(), col, row - 0.5);
  ridges.ridge.at<std::uint8_t>(row, col) = 255;
  ridges.height_mm.at<float>(row, col) = height_mm;
  ridges.point_mm.at<cv::Vec2f>(row, col) =
      cv::Vec2f(static_cast<float>(p.x), static_cast<float>(p.y));
}

// Eight lamps' worth of shadows and ridges, each with its own buffers (copies
// of a cv::Mat would share them).
struct Bench {
  std::vector<LampShadows> shadows;
  std::vector<LampRidges> ridges;
  HorizonParams params;
  Bench() {
    for (int k = 0; k < 8; ++k) {
      shadows.push_back(testing::lit_everywhere());
      ridges.push_back(no_ridges());
    }
    params.agree_with_shadows = false;
  }

  std::vector<HorizonMap> maps() const {
    return horizon_maps(shadows, ridges, far_lamps(), testing::ridge_homography(), params);
  }
};

// Distance in mm from the centre of (row, kColumn) to the point of a ridge at `ridge_row`.
double distance_mm(int row, int ridge_row) {
  return 0.1 * (row - (ridge_row - 0.5));
}

float at(const std::vector<HorizonMap>& maps, int k, int row, int col = kColumn) {
  return maps[static_cast<size_t>(k)].elevation_deg.at<float>(row, col);
}

TEST(HorizonMaps, ElevationOfTheRidgeSeenWalkingTowardTheLamp) {
  Bench bench;
  const cv::Vec3d lamp = far_lamps()[0];
  bench.shadows[0] = testing::wall_shadow(lamp, 2.0);
  bench.ridges[0] = find_ridges(bench.shadows[0], lamp, testing::ridge_homography());
  const auto maps = bench.maps();
  ASSERT_EQ(maps.size(), 8u);
  EXPECT_EQ(maps[0].name, "N");
  EXPECT_DOUBLE_EQ(maps[2].azimuth_deg, 90.0);
  for (const int row : {85, 90, 99, 110, 140}) {
    const double expected = std::atan(2.0 / distance_mm(row, testing::kWallRow + 1)) * kDeg;
    EXPECT_NEAR(at(maps, 0, row), expected, 0.6) << row;
    EXPECT_EQ(at(maps, 4, row), 0.0F) << row;  // nothing to the south
  }
  // North of the wall nothing rises toward the north.
  EXPECT_EQ(at(maps, 0, 60), 0.0F);
  // The far end of the 45-degree shadow is where the horizon falls to 45.
  EXPECT_NEAR(at(maps, 0, 99), 45.0, 1.5);
}

TEST(HorizonMaps, FirstRuleTakesTheNearestRidgeHighestRuleTheHighest) {
  Bench bench;
  put_ridge(bench.ridges[0], 50, kColumn, 3.0F);  // far and high
  put_ridge(bench.ridges[0], 80, kColumn, 0.5F);  // near and low
  const double near = std::atan(0.5 / distance_mm(100, 80)) * kDeg;
  const double far = std::atan(3.0 / distance_mm(100, 50)) * kDeg;
  ASSERT_GT(far, near);
  bench.params.rule = HorizonParams::Rule::first_ridge;
  EXPECT_NEAR(at(bench.maps(), 0, 100), near, 0.05);
  bench.params.rule = HorizonParams::Rule::highest_ridge;
  EXPECT_NEAR(at(bench.maps(), 0, 100), far, 0.05);
}

TEST(HorizonMaps, NeighbourRidgesAverageIntoTheHeight) {
  Bench bench;
  put_ridge(bench.ridges[0], 80, kColumn, 2.0F);
  put_ridge(bench.ridges[1], 80, kColumn + 2, 1.0F);  // NE lamp's ridge, 2 px away
  put_ridge(bench.ridges[4], 80, kColumn + 1, 9.0F);  // an opposing lamp's: not averaged
  bench.params.combine_radius_px = 5.0;
  const double expected = std::atan(1.5 / distance_mm(100, 80)) * kDeg;
  EXPECT_NEAR(at(bench.maps(), 0, 100), expected, 0.05);
}

TEST(HorizonMaps, OpposingRidgeStopsTheWalk) {
  Bench bench;
  put_ridge(bench.ridges[0], 80, kColumn, 2.0F);
  put_ridge(bench.ridges[4], 90, kColumn, 1.0F);  // the S lamp's ridge, between
  const auto maps = bench.maps();
  EXPECT_GT(at(maps, 0, 85), 0.0F);  // before the opposing ridge
  EXPECT_EQ(at(maps, 0, 95), 0.0F);  // beyond it the groove's far wall hides nothing
}

TEST(HorizonMaps, OpposingRidgeInsideTheShadowOfAllThreeValidLampsDoesNotStop) {
  Bench bench;
  put_ridge(bench.ridges[0], 80, kColumn, 2.0F);
  put_ridge(bench.ridges[4], 90, kColumn, 1.0F);
  for (const int k : {7, 0, 1})
    bench.shadows[static_cast<size_t>(k)].shadow.at<std::uint8_t>(90, kColumn) = 255;
  const double expected = std::atan(2.0 / distance_mm(95, 80)) * kDeg;
  EXPECT_NEAR(at(bench.maps(), 0, 95), expected, 0.05);
}

TEST(HorizonMaps, DiagonalRidgesAreNotSlippedThrough) {
  // An 8-connected ridge running NW-SE, crossed by NE lines: every pixel
  // beyond it must meet it.
  Bench bench;
  for (int i = 0; i < 60; ++i)
    put_ridge(bench.ridges[1], 60 + i, 100 + i, 1.0F);
  const auto maps = bench.maps();
  for (int i = 10; i < 50; ++i)
    EXPECT_GT(at(maps, 1, 62 + i, 98 + i), 0.0F) << i;  // two pixels south-west of it
}

TEST(HorizonMaps, AgreeWithWhatEachLampSaw) {
  Bench bench;
  bench.params.agree_with_shadows = true;
  // Lamp N saw cast shadow where no ridge explains it, and light where a
  // (wrong) ridge claims a high horizon.
  bench.shadows[0].cast(cv::Rect(40, 150, 20, 20)).setTo(255);
  bench.shadows[0].shadow(cv::Rect(40, 150, 20, 20)).setTo(255);
  put_ridge(bench.ridges[0], 100, 250, 5.0F);
  const auto maps = bench.maps();
  EXPECT_GE(at(maps, 0, 160, 50), 45.0F + 0.4F);
  EXPECT_LE(at(maps, 0, 110, 250), 45.0F - 0.4F);
  EXPECT_GT(at(maps, 0, 110, 250), 0.0F);  // lowered, not erased
}

TEST(HorizonMaps, NeedAllEightLamps) {
  Bench bench;
  bench.ridges.pop_back();
  EXPECT_THROW(bench.maps(), std::invalid_argument);
}

}  // namespace
}  // namespace horizon::pipeline
