#include "horizon/tools/truth_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace horizon::tools {

cv::Mat lit_by_at_least(const sim::GroundTruth& truth, int lamps) {
  cv::Mat count = cv::Mat::zeros(truth.height, truth.width, CV_8UC1);
  for (const sim::LampTruth& lamp : truth.lamps) {
    cv::Mat shadowed;
    cv::bitwise_or(lamp.cast, lamp.attached, shadowed);
    cv::Mat lit = shadowed == 0;
    cv::add(count, lit / 255, count);
  }
  return count >= lamps;
}

double percentile(std::vector<double> values, double fraction) {
  if (values.empty())
    return 0.0;
  const auto index = static_cast<std::ptrdiff_t>(fraction * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + index, values.end());
  return values[static_cast<size_t>(index)];
}

NormalErrors normal_errors(const pipeline::NormalMaps& estimated, const sim::GroundTruth& truth,
                           const cv::Mat& mask) {
  std::vector<double> angles;
  std::vector<double> albedo_errors;
  int missing = 0;
  for (int row = 0; row < mask.rows; ++row) {
    for (int col = 0; col < mask.cols; ++col) {
      if (!mask.at<uchar>(row, col))
        continue;
      if (!estimated.valid.at<uchar>(row, col)) {
        ++missing;
        angles.push_back(180.0);
        continue;
      }
      const cv::Vec3d n = estimated.normals.at<cv::Vec3f>(row, col);
      const cv::Vec3d t = truth.normals.at<cv::Vec3f>(row, col);
      // atan2 of |n x t| and n . t keeps small angles exact (acos loses them).
      angles.push_back(std::atan2(cv::norm(n.cross(t)), n.dot(t)) * 180.0 / CV_PI);
      const double true_albedo = truth.albedo.at<float>(row, col);
      albedo_errors.push_back(std::abs(estimated.albedo.at<float>(row, col) - true_albedo) /
                              true_albedo);
    }
  }
  NormalErrors errors;
  errors.pixels = static_cast<int>(angles.size());
  errors.median_deg = percentile(angles, 0.5);
  errors.p95_deg = percentile(angles, 0.95);
  errors.albedo_median_relative = percentile(albedo_errors, 0.5);
  errors.missing_fraction = angles.empty() ? 0.0 : static_cast<double>(missing) / angles.size();
  return errors;
}

ShadowScores shadow_scores(const cv::Mat& predicted, const cv::Mat& truth, const cv::Mat& mask) {
  if (predicted.type() != CV_8UC1 || truth.type() != CV_8UC1 || mask.type() != CV_8UC1 ||
      predicted.size() != truth.size() || mask.size() != truth.size()) {
    throw std::invalid_argument("shadow_scores: masks must be CV_8UC1 of one size");
  }
  ShadowScores scores;
  for (int row = 0; row < mask.rows; ++row) {
    const uchar* p = predicted.ptr<uchar>(row);
    const uchar* t = truth.ptr<uchar>(row);
    const uchar* m = mask.ptr<uchar>(row);
    for (int col = 0; col < mask.cols; ++col) {
      if (!m[col])
        continue;
      ++scores.pixels;
      scores.predicted += p[col] ? 1 : 0;
      scores.truth += t[col] ? 1 : 0;
      scores.both += p[col] && t[col] ? 1 : 0;
    }
  }
  const int either = scores.predicted + scores.truth - scores.both;
  const int not_truth = scores.pixels - scores.truth;
  scores.iou = either == 0 ? 1.0 : static_cast<double>(scores.both) / either;
  scores.missed =
      scores.truth == 0 ? 0.0 : static_cast<double>(scores.truth - scores.both) / scores.truth;
  scores.false_shadow =
      not_truth == 0 ? 0.0 : static_cast<double>(scores.predicted - scores.both) / not_truth;
  return scores;
}

ShadowScores mean_scores(const std::vector<ShadowScores>& scores) {
  ShadowScores mean;
  if (scores.empty())
    return mean;
  mean.iou = 0.0;
  for (const ShadowScores& s : scores) {
    mean.iou += s.iou;
    mean.missed += s.missed;
    mean.false_shadow += s.false_shadow;
    mean.pixels += s.pixels;
    mean.predicted += s.predicted;
    mean.truth += s.truth;
    mean.both += s.both;
  }
  const auto n = static_cast<double>(scores.size());
  mean.iou /= n;
  mean.missed /= n;
  mean.false_shadow /= n;
  return mean;
}

}  // namespace horizon::tools
