#include "horizon/pipeline/shadow_threshold.hpp"

#include <gtest/gtest.h>

namespace horizon::pipeline {
namespace {

// A corrected image: lit pixels around `lit` (albedo x cosine), the given
// fraction of them in shadow around `shadow` (stray light), Gaussian noise.
cv::Mat two_modes(double lit, double shadow, double shadow_fraction, double noise) {
  cv::Mat image(300, 400, CV_32FC1);
  cv::RNG rng(5);
  const int shadow_rows = static_cast<int>(shadow_fraction * image.rows);
  for (int row = 0; row < image.rows; ++row) {
    for (int col = 0; col < image.cols; ++col) {
      const double mean = row < shadow_rows ? shadow : lit;
      image.at<float>(row, col) = static_cast<float>(mean + rng.gaussian(noise));
    }
  }
  return image;
}

const cv::Mat kAllValid = cv::Mat(300, 400, CV_8UC1, cv::Scalar(255));

TEST(ShadowThreshold, FallsBetweenTheShadowAndTheLitModes) {
  // Shadows at 0.05 (not black), lit at 0.6, 10% in shadow.
  const ShadowThreshold t = histogram_threshold(two_modes(0.6, 0.05, 0.1, 0.02), kAllValid);
  ASSERT_TRUE(t.from_histogram);
  EXPECT_GT(t.value, 0.05 + 3 * 0.02);  // above nearly every shadow pixel
  EXPECT_LT(t.value, 0.6 - 3 * 0.02);   // below nearly every lit pixel
  EXPECT_LT(t.peak_bin, t.valley_bin);
  EXPECT_EQ(t.smoothed.size(), 256u);
}

TEST(ShadowThreshold, FindsASmallShadowMode) {
  const ShadowThreshold t = histogram_threshold(two_modes(0.7, 0.1, 0.02, 0.02), kAllValid);
  ASSERT_TRUE(t.from_histogram);
  EXPECT_GT(t.value, 0.16);
  EXPECT_LT(t.value, 0.64);
}

TEST(ShadowThreshold, WithoutAShadowModeFallsBackBelowTheLitMode) {
  const ShadowThreshold t = histogram_threshold(two_modes(0.6, 0.6, 0.0, 0.03), kAllValid);
  EXPECT_FALSE(t.from_histogram);
  EXPECT_NEAR(t.value, 0.25 * 0.6, 0.02);
}

TEST(ShadowThreshold, IgnoresInvalidPixels) {
  // The shadow rows are all invalid (clipped or untrusted): no shadow mode left.
  cv::Mat valid = kAllValid.clone();
  valid.rowRange(0, 30).setTo(0);
  const ShadowThreshold t = histogram_threshold(two_modes(0.6, 0.05, 0.1, 0.02), valid);
  EXPECT_FALSE(t.from_histogram);
}

TEST(ShadowThreshold, NoValidPixelsGivesZero) {
  const ShadowThreshold t =
      histogram_threshold(two_modes(0.6, 0.05, 0.1, 0.02), cv::Mat::zeros(300, 400, CV_8UC1));
  EXPECT_FALSE(t.from_histogram);
  EXPECT_EQ(t.value, 0.0);
}

TEST(ShadowThreshold, AFewBrightOutliersDoNotSqueezeTheRange) {
  cv::Mat image = two_modes(0.6, 0.05, 0.1, 0.02);
  image(cv::Rect(0, 299, 100, 1)).setTo(50.0f);  // specular glints, 0.08% of the pixels
  const ShadowThreshold t = histogram_threshold(image, kAllValid);
  ASSERT_TRUE(t.from_histogram);
  EXPECT_GT(t.value, 0.11);
  EXPECT_LT(t.value, 0.54);
}

TEST(ShadowThreshold, RefusesWrongTypes) {
  EXPECT_THROW(histogram_threshold(cv::Mat(4, 4, CV_8UC1), cv::Mat(4, 4, CV_8UC1)),
               std::invalid_argument);
}

}  // namespace
}  // namespace horizon::pipeline
