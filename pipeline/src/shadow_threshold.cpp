#include "horizon/pipeline/shadow_threshold.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "threshold_parts.hpp"
#include "uniform_histogram.hpp"

namespace horizon::pipeline {
namespace {

// Applies `visit` to every masked value, row by row.
template <typename Visit>
void for_each_masked(const cv::Mat& values, const cv::Mat& mask, Visit&& visit) {
  for (int row = 0; row < values.rows; ++row) {
    const float* v = values.ptr<float>(row);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(row);
    for (int col = 0; col < values.cols; ++col) {
      if (m[col])
        visit(v[col]);
    }
  }
}

detail::MaskedStats masked_stats(const cv::Mat& values, const cv::Mat& mask) {
  detail::MaskedStats stats;
  for_each_masked(values, mask, [&](float v) { stats.add(v); });
  return stats;
}

detail::UniformHistogram masked_histogram(const cv::Mat& values, const cv::Mat& mask, int bins,
                                          double top) {
  detail::UniformHistogram hist(bins, top);
  for_each_masked(values, mask, [&](float v) { hist.add(v); });
  return hist;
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

namespace detail {

double fine_top(const MaskedStats& stats) {
  const double largest = stats.largest_value();
  if (largest <= 0.0)
    return 0.0;
  return std::nextafter(largest, std::numeric_limits<double>::infinity());
}

// Values below 0 count in the first bin and values at or above the top in
// the last.
std::vector<double> histogram_counts(const UniformHistogram& hist, const MaskedStats& stats) {
  const int bins = hist.bins();
  std::vector<double> counts(static_cast<size_t>(bins));
  double inside = 0.0;
  for (int i = 0; i < bins; ++i) {
    counts[static_cast<size_t>(i)] = static_cast<double>(hist[i]);
    inside += static_cast<double>(hist[i]);
  }
  const auto total = static_cast<double>(stats.total);
  const auto below = static_cast<double>(stats.below);
  counts.front() += below;
  counts.back() += std::max(0.0, total - inside - below);
  return counts;
}

// To 1/kFineBins of the largest value.
double value_at_percentile(const UniformHistogram& fine, const MaskedStats& stats,
                           double fraction) {
  const double top = fine_top(stats);
  if (top <= 0.0)
    return 0.0;
  const std::vector<double> counts = histogram_counts(fine, stats);
  const double wanted = fraction * static_cast<double>(stats.total);
  double seen = 0.0;
  for (int i = 0; i < kFineBins; ++i) {
    seen += counts[static_cast<size_t>(i)];
    if (seen >= wanted)
      return (i + 1) * top / kFineBins;
  }
  return top;
}

ShadowThreshold threshold_from_histogram(const UniformHistogram& hist, double top,
                                         const MaskedStats& stats,
                                         const ShadowThresholdParams& params) {
  ShadowThreshold result;
  const auto total = static_cast<double>(stats.total);
  result.bin_width = top / params.bins;
  result.smoothed = smooth(histogram_counts(hist, stats), params.smoothing_sigma_bins);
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

}  // namespace detail

ShadowThreshold histogram_threshold(const cv::Mat& corrected, const cv::Mat& valid,
                                    const ShadowThresholdParams& params) {
  if (corrected.type() != CV_32FC1 || valid.type() != CV_8UC1 || corrected.size() != valid.size()) {
    throw std::invalid_argument("shadow threshold needs a CV_32FC1 image and a CV_8UC1 mask");
  }
  const detail::MaskedStats stats = masked_stats(corrected, valid);
  if (stats.total == 0)
    return {};
  const double fine_top = detail::fine_top(stats);
  const double top = fine_top <= 0.0
                         ? 0.0
                         : detail::value_at_percentile(
                               masked_histogram(corrected, valid, detail::kFineBins, fine_top),
                               stats, params.range_percentile);
  if (top <= 0.0)
    return {};
  return detail::threshold_from_histogram(masked_histogram(corrected, valid, params.bins, top), top,
                                          stats, params);
}

}  // namespace horizon::pipeline
