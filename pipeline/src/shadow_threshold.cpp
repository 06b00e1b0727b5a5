#include "horizon/pipeline/shadow_threshold.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace horizon::pipeline {
namespace {

std::vector<float> valid_values(const cv::Mat& corrected, const cv::Mat& valid) {
  std::vector<float> values;
  values.reserve(corrected.total());
  for (int row = 0; row < corrected.rows; ++row) {
    const float* value = corrected.ptr<float>(row);
    const uchar* ok = valid.ptr<uchar>(row);
    for (int col = 0; col < corrected.cols; ++col) {
      if (ok[col])
        values.push_back(value[col]);
    }
  }
  return values;
}

double value_at_percentile(std::vector<float> values, double fraction) {
  const auto index = static_cast<std::ptrdiff_t>(fraction * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + index, values.end());
  return values[static_cast<size_t>(index)];
}

std::vector<double> histogram(const std::vector<float>& values, int bins, double top) {
  std::vector<double> counts(static_cast<size_t>(bins), 0.0);
  for (const float v : values) {
    const int bin = std::clamp(static_cast<int>(v / top * bins), 0, bins - 1);
    counts[static_cast<size_t>(bin)] += 1.0;
  }
  return counts;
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
  const std::vector<float> values = valid_values(corrected, valid);
  if (values.empty())
    return result;
  const double top = value_at_percentile(values, params.range_percentile);
  if (top <= 0.0)
    return result;
  result.bin_width = top / params.bins;
  result.smoothed = smooth(histogram(values, params.bins, top), params.smoothing_sigma_bins);
  const int mode = brightest_mode(result.smoothed);
  const int peak = first_peak(result.smoothed,
                              params.min_peak_bin_fraction * static_cast<double>(values.size()));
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
