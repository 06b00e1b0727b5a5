#include "horizon/pipeline/ridges.hpp"

#include <gtest/gtest.h>

#include "analytic_bench.hpp"
#include "horizon/pipeline/geometry.hpp"
#include "ridge_scenes.hpp"

namespace horizon::pipeline {
namespace {

using testing::kRidgeSize;

TEST(Ridges, WallUnderAFarLampHasItsHeightAlongItsEdge) {
  // A lamp far to the north at 45 degrees: the 2 mm wall's shadow is 2 mm long.
  const cv::Vec3d lamp(0.0, 1e7, 1e7);
  const LampShadows shadows = testing::wall_shadow(lamp, 2.0);
  const LampRidges ridges = find_ridges(shadows, lamp, testing::ridge_homography());
  for (int col = 103; col < 217; ++col) {
    ASSERT_TRUE(ridges.ridge.at<std::uint8_t>(testing::kWallRow + 1, col)) << col;
    EXPECT_NEAR(ridges.height_mm.at<float>(testing::kWallRow + 1, col), 2.0, 0.03) << col;
  }
  EXPECT_EQ(cv::countNonZero(ridges.ridge.rowRange(0, testing::kWallRow + 1)), 0);
  EXPECT_EQ(cv::countNonZero(ridges.ridge.rowRange(testing::kWallRow + 2, kRidgeSize.height)), 0);
}

TEST(Ridges, HeightUsesTheTrueLampPosition) {
  // The bench's lamp, 495 mm north and up: every pixel sees it at its own
  // elevation and azimuth, so the shadow is neither 45 degrees nor straight.
  const cv::Vec3d lamp(0.0, 495.0, 495.0);
  const LampShadows shadows = testing::wall_shadow(lamp, 3.0);
  const LampRidges ridges = find_ridges(shadows, lamp, testing::ridge_homography());
  int checked = 0;
  for (int col = 110; col < 210; ++col) {
    if (!ridges.ridge.at<std::uint8_t>(testing::kWallRow + 1, col))
      continue;
    EXPECT_NEAR(ridges.height_mm.at<float>(testing::kWallRow + 1, col), 3.0, 0.05) << col;
    ++checked;
  }
  EXPECT_GE(checked, 95);
}

TEST(Ridges, ApertureTestRejectsBoundariesAlongTheLight) {
  const cv::Vec3d lamp(0.0, 1e7, 1e7);
  const LampRidges ridges =
      find_ridges(testing::wall_shadow(lamp, 2.0), lamp, testing::ridge_homography());
  // The shadow's corners: one side ray leaves the shadow at once.
  EXPECT_FALSE(ridges.ridge.at<std::uint8_t>(testing::kWallRow + 1, testing::kWallFirstCol));
  EXPECT_FALSE(ridges.ridge.at<std::uint8_t>(testing::kWallRow + 1, testing::kWallEndCol - 1));
  EXPECT_GT(ridges.candidates, ridges.accepted - 1);
}

TEST(Ridges, TwoStepsTowardTheLampMustBeLit) {
  const cv::Vec3d lamp(0.0, 1e7, 1e7);
  LampShadows shadows = testing::wall_shadow(lamp, 2.0);
  // A second shadow two rows north, one lit row between: the wall's edge
  // pixels now see shadow two steps toward the lamp.
  const int row = testing::kWallRow - 1;
  shadows.cast.row(row).colRange(100, 220).setTo(255);
  shadows.shadow.row(row).colRange(100, 220).setTo(255);
  const LampRidges ridges = find_ridges(shadows, lamp, testing::ridge_homography());
  EXPECT_EQ(cv::countNonZero(ridges.ridge.row(testing::kWallRow + 1)), 0);
}

TEST(Ridges, SmallGapsAreLinkedWithTheNeighboursHeight) {
  const cv::Vec3d lamp(0.0, 1e7, 1e7);
  LampShadows shadows = testing::wall_shadow(lamp, 2.0);
  // One speck of shadow two rows north of column 160 fails that column's
  // two-steps test; its neighbours on both sides pass.
  shadows.cast.at<std::uint8_t>(testing::kWallRow - 1, 160) = 255;
  shadows.shadow.at<std::uint8_t>(testing::kWallRow - 1, 160) = 255;
  const LampRidges ridges = find_ridges(shadows, lamp, testing::ridge_homography());
  ASSERT_TRUE(ridges.ridge.at<std::uint8_t>(testing::kWallRow + 1, 160));
  EXPECT_NEAR(ridges.height_mm.at<float>(testing::kWallRow + 1, 160), 2.0, 0.03);
}

TEST(Ridges, ShadowRunningOffTheImageHasNoHeight) {
  const cv::Vec3d lamp(0.0, 1e7, 1e7);
  LampShadows shadows = testing::wall_shadow(lamp, 2.0);
  shadows.cast.colRange(100, 220).rowRange(testing::kWallRow + 1, kRidgeSize.height).setTo(255);
  shadows.shadow = shadows.cast.clone();
  const LampRidges ridges = find_ridges(shadows, lamp, testing::ridge_homography());
  EXPECT_EQ(ridges.accepted, 0);
}

// Attached shadow north of the wall's edge, one lit row between: two rows of
// it right where the two-steps test looks (rows kWallRow - 2 and - 1).
LampShadows wall_with_attached_band_north() {
  LampShadows shadows = testing::wall_shadow(cv::Vec3d(0.0, 1e7, 1e7), 2.0);
  const cv::Rect band(110, testing::kWallRow - 2, 100, 2);
  shadows.attached(band).setTo(255);
  shadows.shadow(band).setTo(255);
  return shadows;
}

TEST(Ridges, AnAttachedOnlyRegionIsLitForTheWalk) {
  // The band is a region of its own without cast shadow: it casts nothing,
  // so the wall's edge below it still passes the two-steps test.
  const cv::Vec3d lamp(0.0, 1e7, 1e7);
  const LampRidges ridges =
      find_ridges(wall_with_attached_band_north(), lamp, testing::ridge_homography());
  for (int col = 115; col < 205; ++col)
    EXPECT_TRUE(ridges.ridge.at<std::uint8_t>(testing::kWallRow + 1, col)) << col;
}

TEST(Ridges, AttachedShadowJoinedToCastShadowIsPartOfItsRegion) {
  // One attached pixel in the lit row touches the band above it and, only
  // diagonally, the wall's shadow: band and shadow are one region, which
  // holds cast shadow, so the band is shadow and no pixel below it passes.
  const cv::Vec3d lamp(0.0, 1e7, 1e7);
  LampShadows shadows = wall_with_attached_band_north();
  const cv::Point bridge(112, testing::kWallRow);
  ASSERT_TRUE(shadows.cast.at<std::uint8_t>(bridge + cv::Point(1, 1)));
  shadows.attached.at<std::uint8_t>(bridge) = 255;
  shadows.shadow.at<std::uint8_t>(bridge) = 255;
  const LampRidges ridges = find_ridges(shadows, lamp, testing::ridge_homography());
  EXPECT_EQ(cv::countNonZero(ridges.ridge.row(testing::kWallRow + 1).colRange(115, 205)), 0);
}

}  // namespace
}  // namespace horizon::pipeline
