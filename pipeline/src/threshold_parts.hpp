#pragma once

// The parts of histogram_threshold (shadow_threshold.cpp), for a caller that
// counts the histograms inside passes it makes anyway (shadow detection
// fills them while computing the ratios) instead of three passes of their
// own. The same bins and the same arithmetic: the same threshold.

#include <cstdint>
#include <limits>
#include <vector>

#include "horizon/pipeline/shadow_threshold.hpp"
#include "uniform_histogram.hpp"

namespace horizon::pipeline::detail {

// The percentile's histogram: this many bins over [0, fine_top(stats)).
constexpr int kFineBins = 8192;

// What one pass over the masked values gives: their count, how many are
// below 0 and the largest (a float: the comparison is in float).
struct MaskedStats {
  std::int64_t total = 0;
  std::int64_t below = 0;
  float largest = -std::numeric_limits<float>::infinity();  // NaNs never count

  void add(float v) {
    ++total;
    below += v < 0.0F ? 1 : 0;
    largest = v > largest ? v : largest;
  }
  void merge(const MaskedStats& other) {
    total += other.total;
    below += other.below;
    largest = other.largest > largest ? other.largest : largest;
  }
  // The largest value, 0 without values.
  double largest_value() const { return total > 0 ? static_cast<double>(largest) : 0.0; }
};

// The top of the percentile's histogram (just above the largest value), or 0
// when the largest value is not positive.
double fine_top(const MaskedStats& stats);

// A histogram's counts as histogram_threshold uses them: values below 0 in
// the first bin, values at or above the top (and NaNs) in the last.
std::vector<double> histogram_counts(const UniformHistogram& hist, const MaskedStats& stats);

// The value below which `fraction` of the values lie, from the percentile's
// histogram (kFineBins over [0, fine_top(stats))).
double value_at_percentile(const UniformHistogram& fine, const MaskedStats& stats, double fraction);

// The threshold from the histogram of `params.bins` bins over [0, top), top
// being value_at_percentile(..., params.range_percentile) > 0.
ShadowThreshold threshold_from_histogram(const UniformHistogram& hist, double top,
                                         const MaskedStats& stats,
                                         const ShadowThresholdParams& params);

}  // namespace horizon::pipeline::detail
