#include "horizon/pipeline/shadow_threshold.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace horizon::pipeline {
namespace {

// Counts of the masked values in `bins` equal bins over [0, top); values below
// 0 count in the first bin and values at or above `top` in the last, as
// cv::calcHist (which is fast on large images) leaves them out.
std::vector<double> histogram(const cv::Mat& values, const cv::Mat& mask, int bins, double top,
                              double total, double below) {
  cv::Mat hist;
  const int channels[] = {0};
  const int sizes[] = {bins};
  const float range[] = {0.0F, static_cast<float>(top)};
  const float* ranges[] = {range};
  cv::calcHist(&values, 1, channels, mask, hist, 1, sizes, ranges);
  std::vector<double> counts(static_cast<size_t>(bins));
  double inside = 0.0;
  for (int i = 0; i < bins; ++i) {
    counts[static_cast<size_t>(i)] = hist.at<float>(i);
    inside += hist.at<float>(i);
  }
  counts.front() += below;
  counts.back() += std::max(0.0, total - inside - below);
  return counts;
}

double count_below_zero(const cv::Mat& values, const cv::Mat& mask) {
  return static_cast<double>(cv::countNonZero((values < 0.0F) & mask));
}

// The value below which `fraction` of the masked values lie, to 1/8192 of the
// largest value.
double value_at_percentile(const cv::Mat& values, const cv::Mat& mask, double total, double below,
                           double fraction) {
  double largest = 0.0;
  cv::minMaxLoc(values, nullptr, &largest, nullptr, nullptr, mask);
  if (largest <= 0.0)
    return 0.0;
  constexpr int kFine = 8192;
  const double top = std::nextafter(largest, std::numeric_limits<double>::infinity());
  const std::vector<double> fine = histogram(values, mask, kFine, top, total, below);
  const double wanted = fraction * total;
  double seen = 0.0;
  for (int i = 0; i < kFine; ++i) {
    seen += fine[static_cast<size_t>(i)];
    if (seen >= wanted)
      return (i + 1) * top / kFine;
  }
  return top;
}

std::vector<double> smooth(const std::vector<double>& counts, double sigma) {
  const int radius = std::max(1, static_cast<int>(std::ceil(3.0 * sigma)));
  std::vector<double> out(counts.size(), 0.0);
  const int n = static_cast<int>(counts.size());
  for (int i = 0; i < n; ++i) {
    double sum = 0.0, weight = 0.0;
    for (int j = std::max(0, i - radius); j <= std::min(n - 1, i + radius); ++j) {
      const double w = std::exp(-0.5 * (i - j) * (i - j) / (sigma * sigma));
      sum += w * counts[static_cast<size_t>(j)];
      weight += w;
    }
    out[static_cast<size_t>(i)] = sum / weight;
  }
  return out;
}

// The first local maximum from the dark end that holds enough pixels.
int first_peak(const std::vector<double>& h, double min_height) {
  const int n = static_cast<int>(h.size());
  for (int i = 0; i < n; ++i) {
    const double left = i > 0 ? h[static_cast<size_t>(i - 1)] : 0.0;
    const double right = i + 1 < n ? h[static_cast<size_t>(i + 1)] : 0.0;
    const double here = h[static_cast<size_t>(i)];
    if (here >= min_height && here >= left && here > right)
      return i;
  }
  return -1;
}

// The first local minimum after `peak`, or -1 when the histogram only falls.
int first_valley(const std::vector<double>& h, int peak) {
  const int n = static_cast<int>(h.size());
  for (int i = peak + 1; i + 1 < n; ++i) {
    if (h[static_cast<size_t>(i)] <= h[static_cast<size_t>(i - 1)] &&
        h[static_cast<size_t>(i)] < h[static_cast<size_t>(i + 1)]) {
      return i;
    }
  }
  return -1;
}

int brightest_mode(const std::vector<double>& h) {
  return static_cast<int>(std::max_element(h.begin(), h.end()) - h.begin());
}

}  // namespace

ShadowThreshold histogram_threshold(const cv::Mat& corrected, const cv::Mat& valid,
                                    const ShadowThresholdParams& params) {
  if (corrected.type() != CV_32FC1 || valid.type() != CV_8UC1 || corrected.size() != valid.size()) {
    throw std::invalid_argument("shadow threshold needs a CV_32FC1 image and a CV_8UC1 mask");
  }
  ShadowThreshold result;
  const double total = cv::countNonZero(valid);
  if (total == 0)
    return result;
  const double below = count_below_zero(corrected, valid);
  const double top = value_at_percentile(corrected, valid, total, below, params.range_percentile);
  if (top <= 0.0)
    return result;
  result.bin_width = top / params.bins;
  result.smoothed = smooth(histogram(corrected, valid, params.bins, top, total, below),
                           params.smoothing_sigma_bins);
  const int mode = brightest_mode(result.smoothed);
  const int peak = first_peak(result.smoothed, params.min_peak_bin_fraction * total);
  const int valley = peak >= 0 && peak < mode ? first_valley(result.smoothed, peak) : -1;
  const bool clear = valley > peak && valley < mode &&
                     result.smoothed[static_cast<size_t>(valley)] <=
                         params.max_valley_ratio * result.smoothed[static_cast<size_t>(peak)];
  if (clear) {
    result.value = (valley + 0.5) * result.bin_width;
    result.from_histogram = true;
    result.peak_bin = peak;
    result.valley_bin = valley;
  } else {
    result.value = params.fallback_fraction * (mode + 0.5) * result.bin_width;
  }
  return result;
}

}  // namespace horizon::pipeline
