#include "horizon/pipeline/linearise.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "horizon/pipeline/reference.hpp"

namespace horizon::pipeline {
namespace {

SessionCamera camera(Response kind, double gamma = 1.0, double black = 0.0) {
  SessionCamera c;
  c.response = {kind, gamma};
  c.black_level = black;
  return c;
}

TEST(Linearise, LinearResponseScalesToFullScale) {
  const cv::Mat stored = (cv::Mat_<ushort>(1, 3) << 0, 32768, 65535);
  const LinearImage linear = linearise(stored, camera(Response::Linear));
  EXPECT_FLOAT_EQ(linear.value.at<float>(0, 0), 0.0f);
  EXPECT_NEAR(linear.value.at<float>(0, 1), 0.5, 1e-4);
  EXPECT_FLOAT_EQ(linear.value.at<float>(0, 2), 1.0f);
}

TEST(Linearise, SrgbIsUndoneByTheStandardCurve) {
  // sRGB 0.5 encodes linear 0.21404; 0.04 lies on the linear toe (0.04 / 12.92).
  EXPECT_NEAR(response_to_linear(0.5, {Response::Srgb, 1.0}), 0.21404, 1e-5);
  EXPECT_NEAR(response_to_linear(0.04, {Response::Srgb, 1.0}), 0.04 / 12.92, 1e-9);
  const cv::Mat stored = (cv::Mat_<uchar>(1, 2) << 128, 255);
  const LinearImage linear = linearise(stored, camera(Response::Srgb));
  EXPECT_NEAR(linear.value.at<float>(0, 0), std::pow((128 / 255.0 + 0.055) / 1.055, 2.4), 1e-6);
  EXPECT_FLOAT_EQ(linear.value.at<float>(0, 1), 1.0f);
}

TEST(Linearise, GammaIsUndone) {
  EXPECT_NEAR(response_to_linear(0.5, {Response::Gamma, 2.2}), std::pow(0.5, 2.2), 1e-12);
}

TEST(Linearise, BlackLevelIsAPedestalInLinearUnits) {
  // Linear response, a pedestal of 4096 codes: 4096 is black, values below it
  // (read noise) stay negative so dark averages are unbiased.
  const cv::Mat stored = (cv::Mat_<ushort>(1, 4) << 0, 4096, 36864, 65535);
  const LinearImage linear = linearise(stored, camera(Response::Linear, 1.0, 4096.0 / 65535.0));
  EXPECT_NEAR(linear.value.at<float>(0, 0), -4096.0 / 65535.0, 1e-6);
  EXPECT_NEAR(linear.value.at<float>(0, 1), 0.0, 1e-6);
  EXPECT_NEAR(linear.value.at<float>(0, 2), 0.5, 1e-4);
}

TEST(Linearise, BlackLevelIsRemovedAfterTheResponseIsUndone) {
  // sRGB output of linear 0.2 + a 0.05 pedestal decodes back to 0.2.
  const double encoded = 1.055 * std::pow(0.25, 1.0 / 2.4) - 0.055;
  const cv::Mat stored =
      (cv::Mat_<ushort>(1, 1) << static_cast<ushort>(std::round(encoded * 65535)));
  const LinearImage linear = linearise(stored, camera(Response::Srgb, 1.0, 0.05));
  EXPECT_NEAR(linear.value.at<float>(0, 0), 0.2, 1e-4);
}

TEST(Linearise, MarksClippedValuesAsSaturated) {
  const cv::Mat stored = (cv::Mat_<uchar>(1, 4) << 10, 251, 253, 255);
  const LinearImage linear = linearise(stored, camera(Response::Linear));
  EXPECT_EQ(linear.saturated.at<uchar>(0, 0), 0);
  EXPECT_EQ(linear.saturated.at<uchar>(0, 1), 0);
  EXPECT_EQ(linear.saturated.at<uchar>(0, 2), 255);  // >= 0.99 of 255
  EXPECT_EQ(linear.saturated.at<uchar>(0, 3), 255);
}

TEST(Linearise, RefusesColourAndFloatImages) {
  EXPECT_THROW(linearise(cv::Mat(2, 2, CV_8UC3), camera(Response::Linear)), std::invalid_argument);
  EXPECT_THROW(linearise(cv::Mat(2, 2, CV_32FC1), camera(Response::Linear)), std::invalid_argument);
  EXPECT_THROW(linearisation_lut(CV_8U, camera(Response::Linear, 1.0, 1.0)), std::invalid_argument);
}

// A constant linear 16-bit image: `value` of full scale everywhere.
cv::Mat constant(double value, cv::Size size = {8, 6}) {
  return cv::Mat(size, CV_16UC1, cv::Scalar(std::round(value * 65535.0)));
}

const SessionCamera kLinear = camera(Response::Linear);
const cv::Matx33d kUnitPixels(1, 0, 0, 0, -1, 0, 0, 0, 1);

TEST(ReferenceCorrection, DividesByTheReferenceAndMultipliesByLz) {
  const cv::Mat target = constant(0.2), white = constant(0.4);
  const CorrectedImage out =
      correct_with_reference({target, white}, cv::Mat(), kLinear, {0.0, 300.0, 400.0}, kUnitPixels);
  // At pixel (0, 0), world (0, 0): l_z = 400 / 500.
  EXPECT_NEAR(out.value.at<float>(0, 0), 0.5 * 0.8, 1e-4);
  EXPECT_EQ(cv::countNonZero(out.valid), 48);
}

TEST(ReferenceCorrection, UsesEachPixelsOwnLampDirection) {
  const cv::Mat target = constant(0.2), white = constant(0.4);
  const CorrectedImage out =
      correct_with_reference({target, white}, cv::Mat(), kLinear, {0.0, 0.0, 3.0}, kUnitPixels);
  // Pixel (4, 0) is 4 mm east of the lamp's foot: l_z = 3 / 5.
  EXPECT_NEAR(out.value.at<float>(0, 4), 0.5 * 0.6, 1e-4);
}

TEST(ReferenceCorrection, SubtractsTheDarkFrameFromBoth) {
  const cv::Mat dark(6, 8, CV_32FC1, cv::Scalar(0.1));
  const cv::Mat target = constant(0.3), white = constant(0.5);
  const CorrectedImage out =
      correct_with_reference({target, white}, dark, kLinear, {0.0, 0.0, 100.0}, kUnitPixels);
  EXPECT_NEAR(out.value.at<float>(0, 0), 0.2 / 0.4, 1e-4);
}

TEST(ReferenceCorrection, MasksDarkReferenceAndClippedPixels) {
  cv::Mat white = constant(0.5);
  white.at<ushort>(2, 3) = 650;  // 2% of the median: outside the lamp's cone
  cv::Mat target = constant(0.3);
  target.at<ushort>(4, 4) = 65535;
  const CorrectedImage out =
      correct_with_reference({target, white}, cv::Mat(), kLinear, {0, 0, 100}, kUnitPixels);
  EXPECT_EQ(out.valid.at<uchar>(2, 3), 0);
  EXPECT_EQ(out.valid.at<uchar>(4, 4), 0);
  EXPECT_EQ(cv::countNonZero(out.valid), 46);
}

TEST(ReferenceCorrection, UndoesTheCameraResponseFirst) {
  // sRGB-coded images: the ratio must be taken of linear values.
  const SessionCamera srgb = camera(Response::Srgb);
  const cv::Mat target(4, 4, CV_8UC1, cv::Scalar(128)), white(4, 4, CV_8UC1, cv::Scalar(255));
  const CorrectedImage out = correct_with_reference({target, white}, cv::Mat(), srgb, {0, 0, 100},
                                                    kUnitPixels, {}, LinearisationParams{1.01});
  EXPECT_NEAR(out.value.at<float>(0, 0), std::pow((128 / 255.0 + 0.055) / 1.055, 2.4), 1e-5);
}

TEST(ReferenceCorrection, BlackReferenceAndMismatchesAreClearErrors) {
  const cv::Mat target = constant(0.3), black = constant(0.0);
  EXPECT_THROW(correct_with_reference({target, black}, cv::Mat(), kLinear, {0, 0, 1}, kUnitPixels),
               std::invalid_argument);
  const cv::Mat small = constant(0.3, {4, 4});
  EXPECT_THROW(correct_with_reference({target, small}, cv::Mat(), kLinear, {0, 0, 1}, kUnitPixels),
               std::invalid_argument);
  const cv::Mat eight_bit(6, 8, CV_8UC1, cv::Scalar(100));
  EXPECT_THROW(
      correct_with_reference({target, eight_bit}, cv::Mat(), kLinear, {0, 0, 1}, kUnitPixels),
      std::invalid_argument);
}

}  // namespace
}  // namespace horizon::pipeline
