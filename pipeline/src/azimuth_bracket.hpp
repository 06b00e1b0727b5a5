#pragma once

// The two directions of a set of horizon maps around an azimuth, as
// relighting interpolates the maps between them. The horizon stage corrects
// its maps through the same interpolation, so both take it from here.

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace horizon::pipeline::detail {

inline constexpr double kStandardStepDeg = 45.0;  // between neighbouring standard azimuths

// A compass bearing in [0, 360).
inline double wrap_azimuth(double azimuth_deg) {
  const double wrapped = std::fmod(azimuth_deg, 360.0);
  return wrapped < 0.0 ? wrapped + 360.0 : wrapped;
}

struct AzimuthBracket {
  int lower;      // index into the DirectionRing's set
  int upper;      // the next one clockwise
  double weight;  // of `upper`: 0 at `lower`, 1 at `upper`
};

// The directions of a set of horizon maps around the compass, in any order
// and any number (8, 16, 32, or a reader's own): the two around an azimuth,
// indices into the set, and the weight of the second, linear in azimuth.
class DirectionRing {
 public:
  explicit DirectionRing(const std::vector<double>& azimuths_deg) {
    const std::size_t n = azimuths_deg.size();
    std::vector<std::size_t> order(n);
    for (std::size_t k = 0; k < n; ++k)
      order[k] = k;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return wrap_azimuth(azimuths_deg[a]) < wrap_azimuth(azimuths_deg[b]);
    });
    for (const std::size_t k : order) {
      sorted_.push_back(wrap_azimuth(azimuths_deg[k]));
      index_.push_back(static_cast<int>(k));
    }
    // For each bin, the last sorted direction at or before the bin's start
    // (n - 1, the last one wrapped round, before the first).
    std::size_t last = n == 0 ? 0 : n - 1;
    std::size_t next = 0;
    for (int bin = 0; bin < kBins; ++bin) {
      const double start = bin * (360.0 / kBins);
      while (next < n && sorted_[next] <= start)
        last = next++;
      bin_[static_cast<std::size_t>(bin)] = static_cast<int>(last);
    }
  }

  std::size_t size() const { return sorted_.size(); }

  AzimuthBracket bracket(double azimuth_deg) const {
    const std::size_t n = sorted_.size();
    if (n < 2)
      return {n == 0 ? 0 : index_[0], n == 0 ? 0 : index_[0], 0.0};
    const double a = wrap_azimuth(azimuth_deg);
    std::size_t lower = n - 1;  // before the first or at and after the last: wrapped round
    if (a >= sorted_[0] && a < sorted_[n - 1]) {
      const auto bin = static_cast<std::size_t>(
          bin_[std::min(static_cast<std::size_t>(a * (kBins / 360.0)), bin_.size() - 1)]);
      lower = bin == n - 1 ? 0 : bin;
      // A direction may lie inside the bin, before `a`.
      while (sorted_[lower + 1] <= a)
        ++lower;
    }
    const std::size_t upper = (lower + 1) % n;
    double span = sorted_[upper] - sorted_[lower];
    double from = a - sorted_[lower];
    if (span <= 0.0)
      span += 360.0;
    if (from < 0.0)
      from += 360.0;
    return {index_[lower], index_[upper], std::clamp(from / span, 0.0, 1.0)};
  }

 private:
  static constexpr int kBins = 1440;  // quarter degrees
  std::vector<double> sorted_;        // wrapped azimuths, ascending
  std::vector<int> index_;            // the input index of each
  std::array<int, kBins> bin_{};
};

}  // namespace horizon::pipeline::detail
