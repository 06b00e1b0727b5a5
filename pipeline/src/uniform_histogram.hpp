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

  double top() const { return top_; }
  double scale() const { return scale_; }
  // add() in two steps, for a caller that works out the bins of many values
  // at once (ratio_bins): the count of one bin, 0 <= bin < bins().
  void add_to_bin(std::int32_t bin) { ++counts_[static_cast<size_t>(bin)]; }
  void add_to_bin(std::int32_t bin, std::uint32_t count) {
    counts_[static_cast<size_t>(bin)] += count;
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
// then a load of the same count). Counted in turn into four lanes (bin-major,
// so a bin's lanes share a cache line) and added to the histogram at the end,
// consecutive increments overlap; the counts are the same. One more bin
// takes the values that are not counted (ratio_bins gives them bins()).
class LaneCounts {
 public:
  explicit LaneCounts(int bins) : bins_(bins), counts_(static_cast<size_t>(bins + 1) * kLanes, 0) {}

  // `turn`: any integer that changes from one value to the next (a column).
  void add(std::int32_t bin, int turn) {
    ++counts_[static_cast<size_t>(bin) * kLanes + static_cast<size_t>(turn & (kLanes - 1))];
  }
  // Adds the counts (without the extra bin) to `hist`, of the same bins,
  // and clears them.
  void move_to(UniformHistogram& hist) {
    for (int bin = 0; bin < bins_; ++bin) {
      std::uint32_t sum = 0;
      for (size_t lane = 0; lane < kLanes; ++lane)
        sum += counts_[static_cast<size_t>(bin) * kLanes + lane];
      hist.add_to_bin(bin, sum);
    }
    std::fill(counts_.begin(), counts_.end(), 0);
  }

 private:
  static constexpr size_t kLanes = 4;  // a power of two
  int bins_;
  std::vector<std::uint32_t> counts_;
};

}  // namespace horizon::pipeline::detail
