// Shadows where the lamp grazes the surface (shadow_evidence.hpp): a cast
// shadow's part just behind the grazing point, where the pixel's own test
// cannot tell it from lit, is recovered by growing the shadow toward the lamp;
// the lit pixels before the grazing point are not taken.

#include <gtest/gtest.h>

#include <cmath>

#include "analytic_bench.hpp"
#include "horizon/pipeline/geometry.hpp"
#include "horizon/pipeline/shadows.hpp"
#include "mask_iou.hpp"

namespace horizon::pipeline {
namespace {

using horizon::testing::mask_iou;

const cv::Size kSceneSize(320, 240);
const cv::Matx33d kSceneH = testing::test_homography(kSceneSize, 0.1);
const cv::Vec3d kGrazingLamp(0.0, 495.0, 495.0);
constexpr float kSceneAlbedo = 0.8F;
constexpr float kSceneAmbient = 0.1F;  // light in shadow, in units of the albedo

// The rows of the profile, north (toward the lamp) to south: a lit slope
// turning away from the lamp down to n . l = 0.05 at row 99, the grazing
// point between rows 99 and 100, then in shadow: n . l rising from 0.02 to
// 0.3 (rows 100-119) and the flat ground (rows 120-159).
constexpr int kLitSlope = 90;
constexpr int kGrazing = 100;
constexpr int kGround = 120;
constexpr int kShadowEnd = 160;

// n . l the profile asks for at a row; flat (negative) outside the slopes.
float profile_cosine(int row) {
  if (row >= kLitSlope && row < kGrazing)
    return 0.05F + 0.028F * static_cast<float>(kGrazing - 1 - row);
  if (row >= kGrazing && row < kGround)
    return 0.02F + 0.28F / 19.0F * static_cast<float>(row - kGrazing);
  return -1.0F;
}

// A normal tilted about the x axis away from the lamp so that n . l = c.
cv::Vec3f profile_normal(const cv::Vec3f& l, float c) {
  if (c < 0.0F)
    return {0.0F, 0.0F, 1.0F};
  const float r = std::hypot(l[1], l[2]);
  const float t = std::acos(c / r) - std::atan2(l[1], l[2]);
  return {0.0F, -std::sin(t), std::cos(t)};
}

struct GrazingScene {
  NormalMaps maps;
  CorrectedImage image;
  cv::Mat truth;  // CV_8UC1 255 = cast shadow
};

// Every pixel also receives the ambient, and photometric stereo (lamps at one
// elevation) fits b = albedo (n + ambient / l_z z): the maps hold what it
// would. In the grazing rows interreflection adds half the ambient again, so
// the pixel's own test misses the shadow where n . l is small.
GrazingScene grazing_scene() {
  GrazingScene s;
  s.maps.normals.create(kSceneSize, CV_32FC3);
  s.maps.albedo.create(kSceneSize, CV_32FC1);
  s.maps.valid = cv::Mat(kSceneSize, CV_8UC1, cv::Scalar(255));
  s.image = {cv::Mat(kSceneSize, CV_32FC1), cv::Mat(kSceneSize, CV_8UC1, cv::Scalar(255))};
  s.truth = cv::Mat::zeros(kSceneSize, CV_8UC1);
  s.truth.rowRange(kGrazing, kShadowEnd) = 255;
  for (int row = 0; row < kSceneSize.height; ++row) {
    for (int col = 0; col < kSceneSize.width; ++col) {
      const cv::Point2d p = pixel_to_world(kSceneH, col, row);
      const cv::Vec3f l =
          lamp_ray(kGrazingLamp, static_cast<float>(p.x), static_cast<float>(p.y)).direction;
      const cv::Vec3f n = profile_normal(l, profile_cosine(row));
      const cv::Vec3f b = kSceneAlbedo * (n + cv::Vec3f(0.0F, 0.0F, kSceneAmbient / l[2]));
      const float fitted_albedo = static_cast<float>(cv::norm(b));
      s.maps.normals.at<cv::Vec3f>(row, col) = b / fitted_albedo;
      s.maps.albedo.at<float>(row, col) = fitted_albedo;
      const bool shadowed = s.truth.at<std::uint8_t>(row, col) != 0;
      const float ambient = row >= kGrazing && row < kGround ? 1.5F * kSceneAmbient : kSceneAmbient;
      s.image.value.at<float>(row, col) = kSceneAlbedo * (ambient + (shadowed ? 0.0F : n.dot(l)));
    }
  }
  return s;
}

TEST(GrazingShadows, GrowthRecoversTheShadowBehindTheGrazingPoint) {
  const GrazingScene s = grazing_scene();
  ShadowParams without;
  without.grazing.grow_to_terminator = false;
  const LampShadows before = detect_shadows(s.image, s.maps, kGrazingLamp, kSceneH, without);
  const LampShadows after = detect_shadows(s.image, s.maps, kGrazingLamp, kSceneH);
  // The pixel's own test finds the ground and the steeper half of the slope only.
  EXPECT_LE(mask_iou(before.cast, s.truth), 0.9);
  EXPECT_EQ(cv::countNonZero(before.cast.rowRange(kGrazing, kGrazing + 3)), 0);
  EXPECT_GT(after.ambient, 0.0);
  EXPECT_DOUBLE_EQ(mask_iou(after.cast, s.truth), 1.0);
}

TEST(GrazingShadows, GrowthStopsAtTheGrazingPoint) {
  const GrazingScene s = grazing_scene();
  const LampShadows shadows = detect_shadows(s.image, s.maps, kGrazingLamp, kSceneH);
  // The lit slope before the grazing point, where n . l rises toward the lamp.
  EXPECT_EQ(cv::countNonZero(shadows.cast.rowRange(0, kGrazing)), 0);
  EXPECT_EQ(cv::countNonZero(shadows.attached), 0);
}

TEST(GrazingShadows, GrowthTakesOnlyPixelsThatLookUnlit) {
  // With the ground's shadow black the ambient is about 0, and the slope's
  // interreflected light is more than twice what a shadow gets there.
  GrazingScene s = grazing_scene();
  s.image.value.rowRange(kGround, kShadowEnd) = 0.0F;
  const LampShadows shadows = detect_shadows(s.image, s.maps, kGrazingLamp, kSceneH);
  EXPECT_LT(shadows.ambient, 0.01);
  EXPECT_EQ(cv::countNonZero(shadows.cast.rowRange(kGrazing, kGrazing + 3)), 0);
}

}  // namespace
}  // namespace horizon::pipeline
