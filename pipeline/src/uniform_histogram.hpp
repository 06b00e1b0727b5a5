#pragma once

// Histograms of float values in uniform bins over [0, top), binned exactly as
// cv::calcHist bins them (the results must not change with it), but filled in
// the passes that compute the values instead of one calcHist pass each.
// Counts are 32-bit, so an 8192-bin histogram (32 KB) stays in the L1 cache
// while a pass fills it: at most kMaxHistogramValues values per histogram.

#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace horizon::pipeline::detail {

inline constexpr double kMaxHistogramValues = 4294967295.0;

class UniformHistogram {
 public:
  // calcHist takes its range as float; the scale is computed in double.
  UniformHistogram(int bins, double top)
      : counts_(static_cast<size_t>(bins), 0),
        top_(static_cast<double>(static_cast<float>(top))),
        scale_(bins / top_) {}

  void add(float value) {
    const double v = value;
    if (v < 0.0 || v >= top_)
      return;  // calcHist leaves values outside the range out
    const int bins = static_cast<int>(counts_.size());
    const int index = std::clamp(cvFloor(v * scale_), 0, bins - 1);
    ++counts_[static_cast<size_t>(index)];
  }

  // Adds another histogram of the same bins (per-worker histograms).
  void merge(const UniformHistogram& other) {
    for (size_t i = 0; i < counts_.size(); ++i)
      counts_[i] += other.counts_[i];
  }

  // Whether `coarse` bins are exactly pairs of this one's bins: the same top
  // and half the scale (a power-of-two factor, so v * scale differs by
  // exactly that factor and the floors agree).
  bool pairs_into(const UniformHistogram& coarse) const {
    return top_ == coarse.top_ && scale_ == 2.0 * coarse.scale_ &&
           counts_.size() == 2 * coarse.counts_.size();
  }
  // Adds this histogram's counts into `coarse`, bin pairs summed
  // (pairs_into(coarse) must hold).
  void add_pairs_to(UniformHistogram& coarse) const {
    for (size_t i = 0; i < coarse.counts_.size(); ++i)
      coarse.counts_[i] += counts_[2 * i] + counts_[2 * i + 1];
  }

  int bins() const { return static_cast<int>(counts_.size()); }
  std::int64_t operator[](int i) const { return counts_[static_cast<size_t>(i)]; }
  std::int64_t total() const {
    std::int64_t sum = 0;
    for (const std::uint32_t c : counts_)
      sum += c;
    return sum;
  }

 private:
  std::vector<std::uint32_t> counts_;
  double top_;
  double scale_;
};

// Neighbouring pixels' values often fall into the same bin of a coarse
// histogram, and then each increment waits for the one before it (a store,
// then a load of the same count). Counted in turn into four copies, merged
// at the end, consecutive increments overlap; the counts are the same.
class InterleavedHistogram {
 public:
  InterleavedHistogram(int bins, double top) : lanes_(kLanes, UniformHistogram(bins, top)) {}

  // `turn`: any integer that changes from one value to the next (a column).
  void add(float value, int turn) { lanes_[static_cast<size_t>(turn & (kLanes - 1))].add(value); }
  void merge(const InterleavedHistogram& other) {
    for (size_t i = 0; i < lanes_.size(); ++i)
      lanes_[i].merge(other.lanes_[i]);
  }
  UniformHistogram merged() const {
    UniformHistogram out = lanes_[0];
    for (size_t i = 1; i < lanes_.size(); ++i)
      out.merge(lanes_[i]);
    return out;
  }
  int bins() const { return lanes_[0].bins(); }

 private:
  static constexpr int kLanes = 4;  // a power of two
  std::vector<UniformHistogram> lanes_;
};

}  // namespace horizon::pipeline::detail
