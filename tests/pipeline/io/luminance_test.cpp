// Colour to the session's greyscale (io/luminance.hpp).

#include "horizon/pipeline/io/luminance.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace horizon::pipeline {
namespace {

const CameraResponse kLumSrgb{Response::Srgb, 1.0};
const CameraResponse kLumLinear{Response::Linear, 1.0};

// One pixel of OpenCV's B, G, R.
template <typename T>
cv::Mat bgr_pixel(T b, T g, T r) {
  cv::Mat image(1, 1, cv::traits::Type<cv::Vec<T, 3>>::value);
  image.at<cv::Vec<T, 3>>(0, 0) = {b, g, r};
  return image;
}

std::uint16_t only_value(const cv::Mat& image) {
  EXPECT_EQ(image.type(), CV_16UC1);
  return image.at<std::uint16_t>(0, 0);
}

TEST(Luminance, DefaultResponsesFollowTheDepth) {
  EXPECT_EQ(default_response(CV_8U).kind, Response::Srgb);
  EXPECT_EQ(default_response(CV_16U).kind, Response::Linear);
}

// Inverse to 1e-7: the standard's two thresholds (0.04045 encoded, 0.0031308
// linear) disagree by 3e-8 at the joint; everywhere else to rounding.
TEST(Luminance, SrgbCurvesAreInverse) {
  for (double v : {0.0, 0.01, 0.04045, 0.2, 0.5, 0.9, 1.0})
    EXPECT_NEAR(from_linear(to_linear(v, kLumSrgb), kLumSrgb), v, 1e-7) << v;
  EXPECT_NEAR(to_linear(0.5, kLumSrgb), 0.214041, 1e-6);  // the standard's value
  const CameraResponse gamma{Response::Gamma, 2.2};
  EXPECT_NEAR(to_linear(0.5, gamma), std::pow(0.5, 2.2), 1e-12);
}

// Worked by hand: sRGB 8-bit R 200, G 100, B 50 are linear 0.577580,
// 0.127438, 0.031896; Y = 0.2126 R + 0.7152 G + 0.0722 B = 0.216240, which
// sRGB encodes as 0.502368, i.e. 32923 of 65535 (one step of tolerance for
// the float arithmetic).
TEST(Luminance, SrgbColourIsLinearisedWeightedAndReencoded) {
  const double y = 0.2126 * to_linear(200 / 255.0, kLumSrgb) +
                   0.7152 * to_linear(100 / 255.0, kLumSrgb) +
                   0.0722 * to_linear(50 / 255.0, kLumSrgb);
  EXPECT_NEAR(y, 0.216240, 1e-6);
  const double expected = std::round(from_linear(y, kLumSrgb) * 65535.0);
  EXPECT_NEAR(expected, 32923.0, 1.0);
  const cv::Mat pixel = bgr_pixel<std::uint8_t>(50, 100, 200);
  EXPECT_NEAR(only_value(session_luminance(pixel, kLumSrgb)), expected, 1.0);
}

TEST(Luminance, LinearSixteenBitIsTheWeightedSum) {
  const cv::Mat pixel = bgr_pixel<std::uint16_t>(10000, 20000, 40000);
  const double expected = 0.2126 * 40000 + 0.7152 * 20000 + 0.0722 * 10000;  // 23230.4
  EXPECT_NEAR(only_value(session_luminance(pixel, kLumLinear)), expected, 1.0);
}

TEST(Luminance, GreyStaysGreyAndAnyClippedChannelIsFullScale) {
  const cv::Mat grey(2, 2, CV_8UC1, cv::Scalar(100));
  EXPECT_EQ(session_luminance(grey, kLumSrgb).at<std::uint16_t>(1, 1), 100 * 257);
  EXPECT_EQ(only_value(session_luminance(bgr_pixel<std::uint8_t>(10, 10, 255), kLumSrgb)), 65535);
  // Equal channels give the same grey as a greyscale image would.
  EXPECT_NEAR(only_value(session_luminance(bgr_pixel<std::uint8_t>(128, 128, 128), kLumSrgb)),
              128 * 257, 1.0);
}

TEST(Luminance, RefusesOtherFormats) {
  EXPECT_THROW(session_luminance(cv::Mat(2, 2, CV_32FC3), kLumSrgb), std::invalid_argument);
  EXPECT_THROW(session_luminance(cv::Mat(2, 2, CV_8UC2), kLumSrgb), std::invalid_argument);
}

}  // namespace
}  // namespace horizon::pipeline
