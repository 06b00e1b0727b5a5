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

namespace {

// Steps along a line from `start` in `step`, one pixel apart (nearest pixel).
class LineWalk {
 public:
  LineWalk(cv::Point2d start, cv::Point2d step, cv::Size size)
      : start_(start), step_(step), size_(size) {}
  // The pixel `i` steps along (negative: back toward the light); false when off the image.
  bool at(int i, cv::Point& pixel) const {
    pixel = {cvRound(start_.x + i * step_.x), cvRound(start_.y + i * step_.y)};
    return pixel.x >= 0 && pixel.y >= 0 && pixel.x < size_.width && pixel.y < size_.height;
  }

 private:
  cv::Point2d start_, step_;
  cv::Size size_;
};

// Steps of the true shadow from step 0 to its end; -1 when the image's edge
// cuts it (its length is unknown).
int true_run(const cv::Mat& truth, const LineWalk& walk) {
  cv::Point p;
  for (int length = 0;; ++length) {
    if (!walk.at(length, p))
      return -1;
    if (!truth.at<uchar>(p))
      return length;
  }
}

// Where the predicted shadow along the line ends, counted from the true
// shadow's start, as a ruler laid from the object's edge reads it: from the
// first predicted shadow pixel between 2 px before the start and 2 px past
// the true run's end, to the first pixel it predicts lit. 0 when nothing is
// predicted there.
int predicted_length(const cv::Mat& predicted, const LineWalk& walk, int true_length) {
  cv::Point p;
  for (int from = -2; from <= true_length + 2; ++from) {
    if (!walk.at(from, p) || !predicted.at<uchar>(p))
      continue;
    int end = from + 1;
    while (walk.at(end, p) && predicted.at<uchar>(p))
      ++end;
    return std::max(0, end);
  }
  return 0;
}

// Whether the object before a run's start (up to 3 px toward the light)
// stands at least the step above it.
bool tall_enough(const Occluders& occluders, const LineWalk& walk) {
  if (occluders.height_mm == nullptr)
    return true;
  const cv::Mat& h = *occluders.height_mm;
  cv::Point start, p;
  walk.at(0, start);
  float highest = h.at<float>(start);
  for (int i = -3; i < 0; ++i) {
    if (walk.at(i, p))
      highest = std::max(highest, h.at<float>(p));
  }
  return highest - h.at<float>(start) >= occluders.min_step_mm;
}

}  // namespace

void add_shadow_lengths(ShadowScores& scores, const cv::Mat& predicted_mask, const cv::Mat& truth,
                        const cv::Mat& mask, cv::Point2d away_px, Occluders occluders,
                        int min_length_px) {
  if (occluders.height_mm != nullptr &&
      (occluders.height_mm->type() != CV_32FC1 || occluders.height_mm->size() != truth.size()))
    throw std::invalid_argument("add_shadow_lengths: heights must be CV_32FC1 the masks' size");
  const double norm = std::hypot(away_px.x, away_px.y);
  if (norm <= 0.0)
    throw std::invalid_argument("add_shadow_lengths: the direction away from the light is zero");
  const cv::Point2d step = away_px / norm;
  scores.length_errors.clear();
  for (int row = 0; row < truth.rows; ++row) {
    for (int col = 0; col < truth.cols; ++col) {
      if (!truth.at<uchar>(row, col) || !mask.at<uchar>(row, col))
        continue;
      const LineWalk walk(cv::Point2d(col, row), step, truth.size());
      cv::Point before;
      if (!walk.at(-1, before) || truth.at<uchar>(before))
        continue;  // not where a cast shadow starts, seen from the light
      const int true_length = true_run(truth, walk);
      if (true_length < min_length_px || !tall_enough(occluders, walk))
        continue;
      const int predicted = predicted_length(predicted_mask, walk, true_length);
      scores.length_errors.push_back(static_cast<float>(std::abs(predicted - true_length)) /
                                     static_cast<float>(true_length));
    }
  }
  scores.length_runs = static_cast<int>(scores.length_errors.size());
  std::vector<double> errors(scores.length_errors.begin(), scores.length_errors.end());
  scores.length_error = percentile(errors, 0.5);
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
    mean.length_errors.insert(mean.length_errors.end(), s.length_errors.begin(),
                              s.length_errors.end());
  }
  mean.length_runs = static_cast<int>(mean.length_errors.size());
  mean.length_error = percentile({mean.length_errors.begin(), mean.length_errors.end()}, 0.5);
  const auto n = static_cast<double>(scores.size());
  mean.iou /= n;
  mean.missed /= n;
  mean.false_shadow /= n;
  return mean;
}

}  // namespace horizon::tools
