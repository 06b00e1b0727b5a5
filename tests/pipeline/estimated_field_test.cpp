// Reference correction without a white reference: each lamp's field
// estimated from the targets themselves (estimated_field.hpp), measured
// against the exact white a card would have shown under the same uneven lamp.

#include "horizon/pipeline/estimated_field.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "analytic_bench.hpp"
#include "horizon/pipeline/linearise.hpp"
#include "horizon/pipeline/normals.hpp"
#include "horizon/pipeline/reference.hpp"

namespace horizon::pipeline {
namespace {

using testing::angle_deg;
using testing::lamp_positions;
using testing::test_homography;

// A reflector's beam aimed off centre and a lens's vignetting: a smooth
// field, different for each lamp, up to 35 % from its mean over the view.
cv::Mat uneven_field(cv::Size size, int lamp) {
  cv::Mat field(size, CV_32FC1);
  const double aim_x = 0.3 * std::cos(lamp * 0.8), aim_y = 0.3 * std::sin(lamp * 1.3);
  for (int row = 0; row < size.height; ++row) {
    for (int col = 0; col < size.width; ++col) {
      const double x = (col - 0.5 * size.width) / (0.5 * size.width);
      const double y = (row - 0.5 * size.height) / (0.5 * size.width);
      const double beam = std::exp(-((x - aim_x) * (x - aim_x) + (y - aim_y) * (y - aim_y)) / 1.5);
      const double vignetting = 1.0 - 0.1 * (x * x + y * y);
      field.at<float>(row, col) = static_cast<float>((1.0 + 0.05 * lamp) * beam * vignetting);
    }
  }
  return field;
}

cv::Mat times_field(const cv::Mat& stored, const cv::Mat& field) {
  cv::Mat f;
  stored.convertTo(f, CV_32F);
  f = f.mul(field);
  cv::Mat out;
  f.convertTo(out, CV_16U);
  return out;
}

struct UnevenBench {
  cv::Size size{320, 240};
  cv::Matx33d h = test_homography(size, 0.2);  // 64 x 48 mm: the bump is a small object
  std::vector<cv::Vec3d> lamps = lamp_positions();
  std::vector<CorrectedImage> with_card;  // corrected with the exact white under the field
  std::vector<cv::Mat> targets, clipped;  // linear
  testing::AnalyticScene scene = testing::bump_scene(size, h);
};

UnevenBench uneven_bench() {
  UnevenBench b;
  const testing::AnalyticScene white = testing::flat_white_scene(b.size);
  for (size_t k = 0; k < b.lamps.size(); ++k) {
    const cv::Mat field = uneven_field(b.size, static_cast<int>(k));
    const cv::Mat target = times_field(testing::render(b.scene, b.lamps[k], b.h), field);
    const cv::Mat card = times_field(testing::render(white, b.lamps[k], b.h), field);
    b.with_card.push_back(correct_with_reference({target, card}, cv::Mat(), {}, b.lamps[k], b.h));
    LinearImage linear = linearise(target, {});
    b.targets.push_back(linear.value);
    b.clipped.push_back(linear.saturated);
  }
  return b;
}

double field_percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(p * static_cast<double>(v.size() - 1))];
}

// The part of the fields all lamps share (a common fall-off, the lens's
// vignetting) cannot be told from the albedo without a card: it is what
// differs between lamps that bends normals, and that the estimate must get.
// The geometric mean of the lamps' fields per pixel.
cv::Mat common_field(const std::vector<cv::Mat>& fields) {
  cv::Mat sum = cv::Mat::zeros(fields.front().size(), CV_32FC1);
  for (const cv::Mat& f : fields) {
    cv::Mat log_f;
    cv::log(f, log_f);
    sum += log_f;
  }
  cv::Mat mean;
  cv::exp(sum / static_cast<double>(fields.size()), mean);
  return mean;
}

TEST(EstimatedField, FollowsEachLampsUnevenBeamWithinTwoPercent) {
  const UnevenBench b = uneven_bench();
  const std::vector<EstimatedField> fields =
      estimate_lamp_fields(b.targets, b.clipped, b.lamps, b.h);
  ASSERT_EQ(fields.size(), b.lamps.size());
  const testing::AnalyticScene white = testing::flat_white_scene(b.size);
  std::vector<cv::Mat> cards, estimates;
  for (size_t k = 0; k < b.lamps.size(); ++k) {
    cv::Mat card;
    times_field(testing::render(white, b.lamps[k], b.h), uneven_field(b.size, static_cast<int>(k)))
        .convertTo(card, CV_32F);
    cards.push_back(card);
    estimates.push_back(fields[k].white);
    EXPECT_GT(fields[k].blocks_kept, 0.8) << "lamp " << k;  // the bump is the rest
  }
  const cv::Mat common_card = common_field(cards), common_estimate = common_field(estimates);
  double worst_common_swing = 0.0;
  for (size_t k = 0; k < b.lamps.size(); ++k) {
    // Each lamp's field relative to the lamps' common one, both ways.
    const cv::Mat truth = cards[k] / common_card, estimated = estimates[k] / common_estimate;
    cv::Mat error;
    cv::absdiff(estimated, truth, error);
    cv::divide(error, truth, error);
    double worst = 0.0;
    cv::Point where;
    cv::minMaxLoc(error, nullptr, &worst, nullptr, &where);
    EXPECT_LT(worst, 0.02) << "lamp " << k << " at " << where << ": " << estimated.at<float>(where)
                           << " vs " << truth.at<float>(where);
    double low = 0.0, high = 0.0;
    cv::minMaxLoc(truth, &low, &high);
    worst_common_swing = std::max(worst_common_swing, high / low);
  }
  EXPECT_GT(worst_common_swing, 1.5);  // the lamps' fields do differ, by more than half
}

TEST(EstimatedField, NormalsMatchThoseOfACardToHalfADegree) {
  const UnevenBench b = uneven_bench();
  const std::vector<EstimatedField> fields =
      estimate_lamp_fields(b.targets, b.clipped, b.lamps, b.h);
  std::vector<CorrectedImage> estimated;
  for (size_t k = 0; k < b.lamps.size(); ++k)
    estimated.push_back(
        correct_with_field(b.targets[k], b.clipped[k], fields[k].white, b.lamps[k], b.h));
  const NormalMaps by_card = estimate_normals(b.with_card, b.lamps, b.h);
  const NormalMaps by_estimate = estimate_normals(estimated, b.lamps, b.h);
  std::vector<double> to_truth, to_card;
  for (int row = 0; row < b.size.height; ++row) {
    for (int col = 0; col < b.size.width; ++col) {
      const auto n = by_estimate.normals.at<cv::Vec3f>(row, col);
      to_truth.push_back(angle_deg(n, b.scene.normals.at<cv::Vec3f>(row, col)));
      to_card.push_back(angle_deg(n, by_card.normals.at<cv::Vec3f>(row, col)));
    }
  }
  EXPECT_LT(field_percentile(to_truth, 0.5), 0.3);
  EXPECT_LT(field_percentile(to_truth, 0.99), 1.0);
  EXPECT_LT(field_percentile(to_card, 0.99), 1.0);
  // Without an estimate (a flat, uniform white stood in), the same images
  // bend the normals by degrees: the field is what the estimate removed.
  std::vector<CorrectedImage> uniform;
  const cv::Mat flat(b.size, CV_32FC1, cv::Scalar(0.3));
  for (size_t k = 0; k < b.lamps.size(); ++k)
    uniform.push_back(correct_with_field(b.targets[k], b.clipped[k], flat, b.lamps[k], b.h));
  const NormalMaps by_uniform = estimate_normals(uniform, b.lamps, b.h);
  std::vector<double> uniform_error;
  for (int row = 0; row < b.size.height; ++row) {
    for (int col = 0; col < b.size.width; ++col) {
      uniform_error.push_back(angle_deg(by_uniform.normals.at<cv::Vec3f>(row, col),
                                        b.scene.normals.at<cv::Vec3f>(row, col)));
    }
  }
  EXPECT_GT(field_percentile(uniform_error, 0.5), 3.0);
}

TEST(EstimatedField, TheAlbedoIsRelativeAndKeepsTheCommonField) {
  const UnevenBench b = uneven_bench();
  const std::vector<EstimatedField> fields =
      estimate_lamp_fields(b.targets, b.clipped, b.lamps, b.h);
  std::vector<CorrectedImage> estimated;
  std::vector<cv::Mat> true_fields;
  for (size_t k = 0; k < b.lamps.size(); ++k) {
    estimated.push_back(
        correct_with_field(b.targets[k], b.clipped[k], fields[k].white, b.lamps[k], b.h));
    true_fields.push_back(uneven_field(b.size, static_cast<int>(k)));
  }
  const NormalMaps maps = estimate_normals(estimated, b.lamps, b.h);
  const cv::Mat common = common_field(true_fields);
  // Albedo over the lamps' common field is the print up to one scale: two
  // neighbouring squares (0.3 and 0.8) near a corner, where the field falls
  // off fastest, keep their ratio.
  const auto flattened = [&](int row, int col) {
    return maps.albedo.at<float>(row, col) / common.at<float>(row, col);
  };
  const double a = flattened(5, 5), c = flattened(5, 15);
  EXPECT_NEAR(std::max(a, c) / std::min(a, c), 0.8 / 0.3, 0.04);
  // The stated scale: the median pixel's albedo near 0.5 (blocks mix the
  // print's two squares, so within the print's contrast of it).
  std::vector<double> albedo;
  for (int row = 0; row < b.size.height; ++row) {
    for (int col = 0; col < b.size.width; ++col)
      albedo.push_back(maps.albedo.at<float>(row, col));
  }
  EXPECT_GT(field_percentile(albedo, 0.5), 0.5 * 0.3 / 0.8);
  EXPECT_LT(field_percentile(albedo, 0.5), 0.5 * 0.8 / 0.3);
}

TEST(EstimatedField, RefusesAnImageWithTooLittleLevelGround) {
  UnevenBench b = uneven_bench();
  for (auto& c : b.clipped)
    c.setTo(255);  // nothing usable
  EXPECT_THROW(estimate_lamp_fields(b.targets, b.clipped, b.lamps, b.h), std::invalid_argument);
  EXPECT_THROW(estimate_lamp_fields({b.targets[0]}, {b.clipped[0]}, {b.lamps[0]}, b.h),
               std::invalid_argument);
}

}  // namespace
}  // namespace horizon::pipeline
