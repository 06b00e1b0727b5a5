// The cast-shadow scores of `horizon eval` on hand-made masks, with exact
// expected values, and their means over groups of lights.

#include <gtest/gtest.h>

#include <algorithm>

#include "horizon/tools/evaluation.hpp"
#include "horizon/tools/truth_metrics.hpp"

namespace horizon::tools {
namespace {

cv::Mat rect_mask(cv::Size size, cv::Rect rect) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
  mask(rect).setTo(255);
  return mask;
}

// 10 x 10 image, the last row excluded: 90 pixels compared.
// P = rows 0-1, cols 0-4 (10 px); T = rows 0-3, cols 0-2 (12 px); P n T = 6 px.
TEST(ShadowScores, OverlappingRectangles) {
  const cv::Size size(10, 10);
  cv::Mat predicted = rect_mask(size, {0, 0, 5, 2});
  cv::Mat truth = rect_mask(size, {0, 0, 3, 4});
  // Outside the mask: must not count.
  predicted.at<uchar>(9, 9) = 255;
  truth.at<uchar>(9, 8) = 255;
  const cv::Mat mask = rect_mask(size, {0, 0, 10, 9});
  const ShadowScores s = shadow_scores(predicted, truth, mask);
  EXPECT_EQ(s.pixels, 90);
  EXPECT_EQ(s.predicted, 10);
  EXPECT_EQ(s.truth, 12);
  EXPECT_EQ(s.both, 6);
  EXPECT_DOUBLE_EQ(s.iou, 6.0 / 16.0);
  EXPECT_DOUBLE_EQ(s.missed, 6.0 / 12.0);
  EXPECT_DOUBLE_EQ(s.false_shadow, 4.0 / 78.0);
}

TEST(ShadowScores, BothEmptyIsPerfect) {
  const cv::Size size(6, 4);
  const cv::Mat none = cv::Mat::zeros(size, CV_8UC1);
  const ShadowScores s = shadow_scores(none, none, cv::Mat(size, CV_8UC1, cv::Scalar(255)));
  EXPECT_EQ(s.pixels, 24);
  EXPECT_DOUBLE_EQ(s.iou, 1.0);
  EXPECT_DOUBLE_EQ(s.missed, 0.0);
  EXPECT_DOUBLE_EQ(s.false_shadow, 0.0);
}

TEST(ShadowScores, ShadowWhereThereIsNone) {
  const cv::Size size(6, 4);
  const cv::Mat predicted = rect_mask(size, {0, 0, 3, 1});
  const ShadowScores s = shadow_scores(predicted, cv::Mat::zeros(size, CV_8UC1),
                                       cv::Mat(size, CV_8UC1, cv::Scalar(255)));
  EXPECT_DOUBLE_EQ(s.iou, 0.0);
  EXPECT_DOUBLE_EQ(s.missed, 0.0);
  EXPECT_DOUBLE_EQ(s.false_shadow, 3.0 / 24.0);
}

TEST(ShadowScores, AllShadowMissed) {
  const cv::Size size(5, 2);
  const cv::Mat all(size, CV_8UC1, cv::Scalar(255));
  const ShadowScores s = shadow_scores(cv::Mat::zeros(size, CV_8UC1), all, all);
  EXPECT_DOUBLE_EQ(s.iou, 0.0);
  EXPECT_DOUBLE_EQ(s.missed, 1.0);
  EXPECT_DOUBLE_EQ(s.false_shadow, 0.0);  // no pixel outside T
}

TEST(ShadowScores, RefusesMismatchedMasks) {
  const cv::Mat a = cv::Mat::zeros(4, 4, CV_8UC1);
  const cv::Mat b = cv::Mat::zeros(4, 5, CV_8UC1);
  EXPECT_THROW(shadow_scores(a, b, a), std::invalid_argument);
  EXPECT_THROW(shadow_scores(a, a, cv::Mat::zeros(4, 4, CV_32FC1)), std::invalid_argument);
}

TEST(ShadowScores, MeanOfRates) {
  ShadowScores a;
  a.iou = 0.5;
  a.missed = 0.25;
  a.false_shadow = 0.1;
  a.pixels = 10;
  ShadowScores b;
  b.iou = 1.0;
  b.missed = 0.0;
  b.false_shadow = 0.0;
  b.pixels = 30;
  const ShadowScores mean = mean_scores({a, b});
  EXPECT_DOUBLE_EQ(mean.iou, 0.75);
  EXPECT_DOUBLE_EQ(mean.missed, 0.125);
  EXPECT_DOUBLE_EQ(mean.false_shadow, 0.05);
  EXPECT_EQ(mean.pixels, 40);
}

LightResult result_of(const std::string& group, int captured, std::optional<double> iou_a,
                      std::optional<double> iou_b) {
  LightResult result;
  result.light.group = group;
  result.light.captured_lamp = captured;
  for (const std::optional<double>& iou : {iou_a, iou_b}) {
    if (iou) {
      ShadowScores s;
      s.iou = *iou;
      result.scores.emplace_back(s);
    } else {
      result.scores.emplace_back(std::nullopt);
    }
  }
  return result;
}

// A light from the west (the image's left): shadows run to the right. A
// 4 px occluder column at cols 4-7, rows 2-7 casts a true shadow of 10 px
// (cols 8-17) on rows 2-7; the prediction starts 1 px late and ends at col 14
// on rows 2-4 (read from the true start: 7 px, error 3/10), is exact on rows
// 5-6, and is missing on row 7 (error 1).
TEST(ShadowLengths, AlongLinesAwayFromTheLight) {
  const cv::Size size(30, 10);
  const cv::Mat mask = rect_mask(size, {0, 0, 30, 10});
  const cv::Mat truth = rect_mask(size, {8, 2, 10, 6});
  cv::Mat predicted = rect_mask(size, {9, 2, 6, 3});
  predicted(cv::Rect(8, 5, 10, 2)).setTo(255);
  ShadowScores s = shadow_scores(predicted, truth, mask);
  add_shadow_lengths(s, predicted, truth, mask, {1.0, 0.0});
  ASSERT_EQ(s.length_runs, 6);
  std::vector<float> errors = s.length_errors;
  std::sort(errors.begin(), errors.end());
  EXPECT_FLOAT_EQ(errors[0], 0.0f);
  EXPECT_FLOAT_EQ(errors[1], 0.0f);
  EXPECT_FLOAT_EQ(errors[2], 0.3f);
  EXPECT_FLOAT_EQ(errors[4], 0.3f);
  EXPECT_FLOAT_EQ(errors[5], 1.0f);
  EXPECT_NEAR(s.length_error, 0.3, 1e-6);  // the nearest rank below the middle
}

TEST(ShadowLengths, RunsCutByTheEdgeAreNotMeasured) {
  const cv::Size size(20, 6);
  cv::Mat mask = rect_mask(size, {0, 0, 20, 6});
  cv::Mat truth = rect_mask(size, {10, 0, 10, 3});  // reaches the right edge: not measured
  truth(cv::Rect(3, 4, 5, 1)).setTo(255);           // cols 3-7: measured
  cv::Mat predicted = truth.clone();
  predicted.at<uchar>(4, 5) = 0;  // a hole: the predicted shadow ends there
  ShadowScores s = shadow_scores(predicted, truth, mask);
  add_shadow_lengths(s, predicted, truth, mask, {1.0, 0.0});
  ASSERT_EQ(s.length_runs, 1);
  EXPECT_NEAR(s.length_error, 3.0 / 5.0, 1e-6);
  // A light from the east: the same run starts at col 7, seen from there.
  add_shadow_lengths(s, cv::Mat::zeros(size, CV_8UC1), truth, mask, {-1.0, 0.0});
  EXPECT_EQ(s.length_runs, 1);
  EXPECT_DOUBLE_EQ(s.length_error, 1.0);  // nothing predicted
  // Starts outside the mask are not measured.
  mask.at<uchar>(4, 7) = 0;
  add_shadow_lengths(s, truth, truth, mask, {-1.0, 0.0});
  EXPECT_EQ(s.length_runs, 0);
}

TEST(ShadowLengths, GroupsPoolTheirLightsRuns) {
  ShadowScores a, b;
  a.length_errors = {0.1f, 0.2f, 0.3f};
  b.length_errors = {0.9f};
  const ShadowScores mean = mean_scores({a, b});
  EXPECT_EQ(mean.length_runs, 4);
  EXPECT_NEAR(mean.length_error, 0.2, 1e-6);  // pooled, not the mean of the medians (0.55)
}

// A set missing at any light of a group has no mean for that group.
TEST(GroupMeans, PerGroupAndOverAllNovelLights) {
  const std::vector<LightResult> lights{
      result_of("captured", 0, 0.9, std::nullopt), result_of("captured", 1, 0.7, std::nullopt),
      result_of("novel-20", -1, 0.4, 0.2),         result_of("novel-20", -1, 0.6, 0.4),
      result_of("novel-45-between", -1, 0.2, 0.9),
  };
  const std::vector<GroupResult> groups = group_means(lights, 2);
  ASSERT_EQ(groups.size(), 6U);
  EXPECT_EQ(groups[0].group.id, "captured");
  EXPECT_EQ(groups[0].lights, 2);
  ASSERT_TRUE(groups[0].means[0]);
  EXPECT_NEAR(groups[0].means[0]->iou, 0.8, 1e-12);
  EXPECT_FALSE(groups[0].means[1]);
  EXPECT_EQ(groups[1].group.id, "novel-20");
  EXPECT_NEAR(groups[1].means[1]->iou, 0.3, 1e-12);
  EXPECT_EQ(groups[2].lights, 0);  // novel-30: no lights here
  EXPECT_FALSE(groups[2].means[0]);
  EXPECT_EQ(groups[4].group.id, "novel-45-between");
  EXPECT_NEAR(groups[4].means[0]->iou, 0.2, 1e-12);
  EXPECT_EQ(groups[5].group.id, "novel");
  EXPECT_EQ(groups[5].lights, 3);
  EXPECT_NEAR(groups[5].means[0]->iou, 0.4, 1e-12);
  EXPECT_NEAR(groups[5].means[1]->iou, 0.5, 1e-12);
}

}  // namespace
}  // namespace horizon::tools
