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

TEST(Linearise, BlackLevelIsRemovedBeforeTheResponse) {
  // A black level of 4096 codes: 4096 is black, full scale stays full scale.
  const cv::Mat stored = (cv::Mat_<ushort>(1, 4) << 0, 4096, 34816, 65535);
  const LinearImage linear = linearise(stored, camera(Response::Linear, 1.0, 4096.0 / 65535.0));
  EXPECT_FLOAT_EQ(linear.value.at<float>(0, 0), 0.0f);
  EXPECT_NEAR(linear.value.at<float>(0, 1), 0.0, 1e-6);
  EXPECT_NEAR(linear.value.at<float>(0, 2), 0.5, 1e-4);
  EXPECT_NEAR(linear.value.at<float>(0, 3), 1.0, 1e-6);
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

LinearImage constant(float value, cv::Size size = {8, 6}) {
  return {cv::Mat(size, CV_32FC1, value), cv::Mat::zeros(size, CV_8UC1)};
}

TEST(ReferenceCorrection, DividesByTheReferenceAndMultipliesByLz) {
  const cv::Matx33d h(1, 0, 0, 0, -1, 0, 0, 0, 1);
  const cv::Vec3d lamp(0.0, 300.0, 400.0);
  const CorrectedImage out =
      correct_with_reference(constant(0.2f), constant(0.4f), cv::Mat(), lamp, h);
  // At pixel (0, 0), world (0, 0): l_z = 400 / 500.
  EXPECT_NEAR(out.value.at<float>(0, 0), 0.5 * 0.8, 1e-6);
  EXPECT_EQ(cv::countNonZero(out.valid), 48);
}

TEST(ReferenceCorrection, SubtractsTheDarkFrameFromBoth) {
  const cv::Matx33d h(1, 0, 0, 0, -1, 0, 0, 0, 1);
  const cv::Mat dark(6, 8, CV_32FC1, 0.1f);
  const CorrectedImage out =
      correct_with_reference(constant(0.3f), constant(0.5f), dark, {0.0, 0.0, 100.0}, h);
  EXPECT_NEAR(out.value.at<float>(0, 0), 0.2 / 0.4 * 1.0, 1e-6);
}

TEST(ReferenceCorrection, MasksDarkReferenceAndClippedPixels) {
  const cv::Matx33d h(1, 0, 0, 0, -1, 0, 0, 0, 1);
  LinearImage white = constant(0.5f);
  white.value.at<float>(2, 3) = 0.01f;  // 2% of the median: outside the lamp's cone
  LinearImage target = constant(0.3f);
  target.saturated.at<uchar>(4, 4) = 255;
  const CorrectedImage out = correct_with_reference(target, white, cv::Mat(), {0, 0, 100}, h);
  EXPECT_EQ(out.valid.at<uchar>(2, 3), 0);
  EXPECT_EQ(out.valid.at<uchar>(4, 4), 0);
  EXPECT_EQ(cv::countNonZero(out.valid), 46);
}

TEST(ReferenceCorrection, BlackReferenceIsAClearError) {
  const cv::Matx33d h = cv::Matx33d::eye();
  EXPECT_THROW(correct_with_reference(constant(0.3f), constant(0.0f), cv::Mat(), {0, 0, 1}, h),
               std::invalid_argument);
}

}  // namespace
}  // namespace horizon::pipeline
