#include "horizon/pipeline/shadows.hpp"

#include <gtest/gtest.h>

#include "analytic_bench.hpp"
#include "horizon/pipeline/geometry.hpp"
#include "mask_iou.hpp"

namespace horizon::pipeline {
namespace {

using horizon::testing::mask_iou;

const cv::Size kSize(320, 240);
const cv::Matx33d kH = testing::test_homography(kSize, 0.1);
const cv::Vec3d kNorthLamp(0.0, 495.0, 495.0);

// Flat surface printed with a checkerboard of dark (0.15) and light (0.8)
// albedo, so a grey-level threshold would take the dark squares for shadow.
NormalMaps printed_plane() {
  NormalMaps maps;
  maps.normals = cv::Mat(kSize, CV_32FC3, cv::Scalar(0, 0, 1));
  maps.albedo.create(kSize, CV_32FC1);
  for (int row = 0; row < kSize.height; ++row) {
    for (int col = 0; col < kSize.width; ++col)
      maps.albedo.at<float>(row, col) = ((row / 20 + col / 20) % 2) != 0 ? 0.15F : 0.8F;
  }
  maps.valid = cv::Mat(kSize, CV_8UC1, cv::Scalar(255));
  return maps;
}

// What the lamp shows: albedo * n . l, and `shadow_level` of it inside `shadow`.
CorrectedImage observe(const NormalMaps& maps, const cv::Mat& shadow, double shadow_level) {
  CorrectedImage image{cv::Mat(kSize, CV_32FC1), cv::Mat(kSize, CV_8UC1, cv::Scalar(255))};
  for (int row = 0; row < kSize.height; ++row) {
    for (int col = 0; col < kSize.width; ++col) {
      const cv::Point2d p = pixel_to_world(kH, col, row);
      const LampRay ray = lamp_ray(kNorthLamp, static_cast<float>(p.x), static_cast<float>(p.y));
      const float cosine = std::max(0.0F, maps.normals.at<cv::Vec3f>(row, col).dot(ray.direction));
      const float lit = maps.albedo.at<float>(row, col) * cosine;
      image.value.at<float>(row, col) =
          shadow.at<std::uint8_t>(row, col) ? static_cast<float>(shadow_level) * lit : lit;
    }
  }
  return image;
}

TEST(Shadows, PrintedDarkSquaresAreNotShadow) {
  const NormalMaps maps = printed_plane();
  cv::Mat truth = cv::Mat::zeros(kSize, CV_8UC1);
  truth(cv::Rect(50, 60, 90, 35)) = 255;  // over both dark and light squares
  const LampShadows s = detect_shadows(observe(maps, truth, 0.15), maps, kNorthLamp, kH);
  EXPECT_DOUBLE_EQ(mask_iou(s.cast, truth), 1.0);
  EXPECT_EQ(cv::countNonZero(s.attached), 0);
  EXPECT_GT(s.ratio_threshold, 0.15);
  EXPECT_LT(s.ratio_threshold, 1.0);
}

TEST(Shadows, ThresholdRisesWithTheShadowLevel) {
  // Stray light and interreflection lift the shadow: the boundary between
  // lit and shadow moves up with it and still separates them.
  const NormalMaps maps = printed_plane();
  cv::Mat truth = cv::Mat::zeros(kSize, CV_8UC1);
  truth(cv::Rect(100, 20, 60, 150)) = 255;
  const LampShadows dim = detect_shadows(observe(maps, truth, 0.1), maps, kNorthLamp, kH);
  const LampShadows bright = detect_shadows(observe(maps, truth, 0.4), maps, kNorthLamp, kH);
  EXPECT_GT(bright.ratio_threshold, dim.ratio_threshold);
  EXPECT_DOUBLE_EQ(mask_iou(bright.cast, truth), 1.0);
  EXPECT_DOUBLE_EQ(mask_iou(dim.cast, truth), 1.0);
}

TEST(Shadows, FacingAwayIsAttachedNotCast) {
  NormalMaps maps = printed_plane();
  // A band tilted 60 degrees toward the south faces away from the north lamp at 45 degrees up.
  const cv::Vec3f away(0.0F, -std::sin(60.0F * 3.14159265F / 180.0F),
                       std::cos(60.0F * 3.14159265F / 180.0F));
  maps.normals(cv::Rect(0, 100, kSize.width, 10)).setTo(cv::Scalar(away[0], away[1], away[2]));
  const cv::Mat none = cv::Mat::zeros(kSize, CV_8UC1);
  const LampShadows s = detect_shadows(observe(maps, none, 0.0), maps, kNorthLamp, kH);
  cv::Mat band = cv::Mat::zeros(kSize, CV_8UC1);
  band(cv::Rect(0, 100, kSize.width, 10)) = 255;
  EXPECT_DOUBLE_EQ(mask_iou(s.attached, band), 1.0);
  EXPECT_EQ(cv::countNonZero(s.cast), 0);
  EXPECT_DOUBLE_EQ(mask_iou(s.shadow, band), 1.0);
}

TEST(Shadows, DropsCastRegionsBelowTheMinimumSize) {
  const NormalMaps maps = printed_plane();
  cv::Mat truth = cv::Mat::zeros(kSize, CV_8UC1);
  truth(cv::Rect(40, 40, 50, 50)) = 255;
  truth(cv::Rect(200, 200, 2, 1)) = 255;  // 2 px: noise, not a shadow
  ShadowParams params;
  params.min_cast_area_px = 3;
  const LampShadows s = detect_shadows(observe(maps, truth, 0.1), maps, kNorthLamp, kH, params);
  EXPECT_EQ(cv::countNonZero(s.cast), 50 * 50);
  EXPECT_EQ(s.cast.at<std::uint8_t>(200, 200), 0);
}

TEST(Shadows, PixelsWithoutANormalFallBackToTheGreyThreshold) {
  NormalMaps maps = printed_plane();
  maps.albedo.setTo(0.8F);
  maps.valid(cv::Rect(0, 0, 40, 40)) = 0;
  cv::Mat truth = cv::Mat::zeros(kSize, CV_8UC1);
  truth(cv::Rect(0, 0, 20, 40)) = 255;
  const LampShadows s = detect_shadows(observe(maps, truth, 0.1), maps, kNorthLamp, kH);
  EXPECT_EQ(cv::countNonZero(s.cast(cv::Rect(0, 0, 40, 40))), 20 * 40);
  EXPECT_EQ(cv::countNonZero(s.cast(cv::Rect(0, 0, 20, 40))), 20 * 40);
}

TEST(Shadows, RefusesMapsOfAnotherSize) {
  NormalMaps maps = printed_plane();
  maps.valid = cv::Mat(10, 10, CV_8UC1, cv::Scalar(255));
  const CorrectedImage image = observe(printed_plane(), cv::Mat::zeros(kSize, CV_8UC1), 0.1);
  EXPECT_THROW(detect_shadows(image, maps, kNorthLamp, kH), std::invalid_argument);
}

}  // namespace
}  // namespace horizon::pipeline
