#pragma once

// Shadow detection's first pass (shadows.cpp): per pixel the ratio of the
// observed value to what the normal and albedo predict, the attached shadow
// and the validity, with the counts the later passes and the ratio's
// histogram threshold need. In a file of its own, built with the flags that
// let its lamp-direction loop vectorise (pipeline/CMakeLists.txt).

#include <cstdint>
#include <mutex>
#include <opencv2/core.hpp>
#include <vector>

#include "horizon/pipeline/geometry.hpp"
#include "horizon/pipeline/shadows.hpp"
#include "threshold_parts.hpp"
#include "uniform_histogram.hpp"

namespace horizon::pipeline::detail {

constexpr int kMedianBins = 4096;

// Runs body(rows, sums) on OpenCV's workers, each range with its own sums,
// merged into `total` as the ranges finish (histograms per worker instead of
// one calcHist pass over the whole image each).
template <typename Sums, typename Body>
void parallel_rows(int rows, Sums& total, Body&& body) {
  std::mutex merging;
  cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
    Sums sums = total.empty_like();
    body(range, sums);
    const std::lock_guard<std::mutex> lock(merging);
    total.merge(sums);
  });
}

// Besides the median's histogram, the first pass counts what the ratio's
// histogram threshold needs before its own histogram: the ratios' count,
// sign and largest value, and the histogram of its percentile. That one's
// range ends just above the largest ratio, which is almost always the clamp
// (`ratio_range`): counted on that guess, and again in a pass of its own
// when the guess was wrong.
struct FirstPassSums {
  explicit FirstPassSums(double ratio_range)
      : range(ratio_range), ratios(kMedianBins, range), fine(kFineBins, guessed_fine_top(range)) {}
  FirstPassSums empty_like() const { return FirstPassSums(range); }
  // With the standard bins the median's histogram is the percentile's with
  // bin pairs summed: one histogram counted per pixel instead of two.
  bool median_from_fine() const { return fine.pairs_into(ratios); }
  void add(float ratio) {
    if (!median_from_fine())
      ratios.add(ratio);
    stats.add(ratio);
    fine.add(ratio);
  }
  // Completes the median's histogram once every worker's counts are merged.
  void finish() {
    if (median_from_fine())
      fine.add_pairs_to(ratios);
  }
  void merge(const FirstPassSums& other) {
    known += other.known;
    no_normal += other.no_normal;
    ratios.merge(other.ratios);
    stats.merge(other.stats);
    fine.merge(other.fine);
  }
  // fine_top() when the largest ratio is the clamp.
  static double guessed_fine_top(double ratio_range) {
    MaskedStats clamped;
    clamped.add(static_cast<float>(ratio_range));
    return fine_top(clamped);
  }
  double range;
  std::int64_t known = 0;      // pixels with a ratio
  std::int64_t no_normal = 0;  // valid pixels without a normal
  UniformHistogram ratios;
  MaskedStats stats;
  UniformHistogram fine;
};

// The pixels of one row whose ratio is meaningful: valid in the image, with
// a normal and not attached, exactly where the first pass computed a ratio
// (so no full-size mask of them is written and read back).
struct RatioKnownRow {
  const std::uint8_t* image_ok;
  const std::uint8_t* normal_ok;
  const std::uint8_t* attached;
  // Without branches (the three bytes are loaded anyway).
  bool operator[](int col) const {
    return (image_ok[col] != 0) & (normal_ok[col] != 0) & (attached[col] == 0);
  }
};

// What the passes after the first need besides the outputs. n . l is not
// kept per pixel (a full-size float image, fresh memory for every lamp): the
// later passes need it only at the few dark or grazing pixels and compute it
// again there, the same way, so it is the same value.
struct Work {
  const CorrectedImage* image = nullptr;
  const cv::Mat* attached = nullptr;  // the lamp's attached shadow
  const cv::Mat* world_mm = nullptr;
  const NormalMaps* maps = nullptr;
  cv::Vec3d lamp_mm;

  RatioKnownRow has_ratio(int row) const {
    return {image->valid.ptr<std::uint8_t>(row), maps->valid.ptr<std::uint8_t>(row),
            attached->ptr<std::uint8_t>(row)};
  }
  float cosine(int row, int col) const {
    const cv::Vec2f& world = world_mm->ptr<cv::Vec2f>(row)[col];
    const LampRay ray = lamp_ray(lamp_mm, world[0], world[1]);
    return maps->normals.ptr<cv::Vec3f>(row)[col].dot(ray.direction);
  }
};

// One lamp's part of the first pass: its image, its outputs (allocated at
// the image's size) and its counts.
struct FirstPassLamp {
  const CorrectedImage* image = nullptr;
  cv::Vec3d lamp_mm;
  LampShadows* out = nullptr;
  FirstPassSums* sums = nullptr;
};

// Fills ratio, attached and valid in one pass, every pixel written (no zeroing pass first), and
// counts the ratios' histogram for their median. With several lamps, each
// row is done for every lamp before the next row: the normals, albedo and
// world positions the lamps share are read from memory once instead of once
// per lamp (the pass is bound by memory traffic, not arithmetic).
void predict_and_compare(const std::vector<FirstPassLamp>& lamps, const NormalMaps& maps,
                         const cv::Mat& world_mm, const ShadowParams& params);

// Per pixel of a row, the bin UniformHistogram(bins, top) would count its
// ratio in, or `bins` where it counts none: no ratio (RatioKnownRow) or
// outside [0, top). In a loop that vectorises; the same binning as
// UniformHistogram::add, which bins a NaN in bin 0 (cvFloor of a NaN is
// INT_MIN on x86, clamped) and so does this, without converting a NaN.
void ratio_bins(int width, const float* ratio, const RatioKnownRow& known, double top, double scale,
                int bins, std::int32_t* out);

// The smallest float f with f >= t, so that `v < f` is `v < t` for every
// float v (compared in double, as the tests are written).
float float_at_or_above(double t);

// A row of the cast candidates' pass (shadows.cpp), in a loop that
// vectorises (here, for this file's flags): `cast` = 1 where the pixel is
// dark and not attached, else 0; `grazing` = 1 where it is not dark by the
// image's threshold but must still be tested against the grazing threshold,
// which needs its n . l (the caller's, at those few pixels).
struct CastRowInputs {
  const float* ratio;
  const std::uint8_t* image_ok;
  const std::uint8_t* normal_ok;
  const std::uint8_t* attached;
  const float* value;
};
struct CastRowLimits {
  float ratio_below;    // dark below this ratio (the image's threshold)
  float grazing_below;  // below this ratio the grazing test may still find it dark
  bool grazing;         // whether there is a grazing test (a known ambient)
  float grey_below;     // without a normal: dark below this value
};
// Returns the number of pixels marked in `grazing`.
int mark_cast_row(int width, const CastRowInputs& in, const CastRowLimits& limits,
                  std::uint8_t* cast, std::uint8_t* grazing);

}  // namespace horizon::pipeline::detail
