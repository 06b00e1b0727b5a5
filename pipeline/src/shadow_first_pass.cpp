#include "shadow_first_pass.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "mask_value.hpp"

namespace horizon::pipeline::detail {
namespace {

// n . l for a row of pixels, every pixel, valid or not: the same operations
// as Work::cosine (lamp_ray, then Vec3f::dot from 0), in a loop without
// branches that the compiler vectorises (this file is built with -O3
// -fno-math-errno, which changes no result, only lets sqrt vectorise).
void row_cosines(const cv::Vec3d& lamp_mm, const cv::Vec2f* world, const cv::Vec3f* normal,
                 int width, float* cosine) {
  const auto lx = static_cast<float>(lamp_mm[0]);
  const auto ly = static_cast<float>(lamp_mm[1]);
  const auto dz = static_cast<float>(lamp_mm[2]);
  const float* w = world[0].val;
  const float* n = normal[0].val;
  for (int col = 0; col < width; ++col) {
    const float dx = lx - w[2 * col];
    const float dy = ly - w[2 * col + 1];
    const float d = std::sqrt(dx * dx + dy * dy + dz * dz);
    float dot = 0.0F;
    dot += n[3 * col] * (dx / d);
    dot += n[3 * col + 1] * (dy / d);
    dot += n[3 * col + 2] * (dz / d);
    cosine[col] = dot;
  }
}

// Scratch rows of one worker.
struct RowScratch {
  explicit RowScratch(int width)
      : cosines(static_cast<size_t>(width)),
        known(static_cast<size_t>(width)),
        bins(static_cast<size_t>(width)) {}
  std::vector<float> cosines;
  std::vector<std::uint8_t> known;  // 1 where the pixel got a ratio
  std::vector<std::int32_t> bins;   // the percentile histogram's bin of its ratio
};

// The largest float f with f <= t, so that `c <= f` is `c <= t` for every
// float c (compared in double, as the test was written).
float float_at_or_below(double t) {
  float f = static_cast<float>(t);
  if (static_cast<double>(f) > t)
    f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

// The outputs of one row, in a loop without branches that the compiler
// vectorises (its arrays never overlap: __restrict says so). Ratios are
// computed everywhere and kept where they mean something: dividing by a
// meaningless prediction gives at most an infinity or a NaN that is not kept.
// Returns the number of valid pixels without a normal.
int compare_pixels(int width, const float* __restrict cosine, const float* __restrict value,
                   const std::uint8_t* __restrict image_ok, const float* __restrict albedo,
                   const std::uint8_t* __restrict normal_ok, float* __restrict ratio,
                   std::uint8_t* __restrict attached, std::uint8_t* __restrict valid,
                   std::uint8_t* __restrict known, float attached_max, float range) {
  int no_normal_count = 0;
  for (int col = 0; col < width; ++col) {
    const std::uint8_t ok = (image_ok[col] != 0) & (normal_ok[col] != 0);
    const std::uint8_t is_attached = ok & (cosine[col] <= attached_max);
    const std::uint8_t has_ratio = ok & !(cosine[col] <= attached_max);
    // Pixels without a normal are classified by grey level (bitwise, as
    // the masks were combined before).
    const auto no_normal = static_cast<std::uint8_t>(image_ok[col] & ~normal_ok[col]);
    no_normal_count += no_normal != 0 ? 1 : 0;
    const float quotient = value[col] / (albedo[col] * cosine[col]);
    // std::min(quotient, range), spelled out so it vectorises.
    const float r = range < quotient ? range : quotient;
    ratio[col] = has_ratio ? r : 0.0F;
    attached[col] = static_cast<std::uint8_t>(is_attached * kOn);
    valid[col] = ok ? kOn : no_normal;
    known[col] = has_ratio;
  }
  return no_normal_count;
}

// One lamp's row of the first pass: the outputs, then the counts from a
// second loop over the pixels that got a ratio, in pixel order.
void compare_row(const FirstPassLamp& lamp, const NormalMaps& maps, const cv::Mat& world_mm,
                 const ShadowParams& params, int row, RowScratch& scratch, FirstPassSums& part) {
  const int width = world_mm.cols;
  row_cosines(lamp.lamp_mm, world_mm.ptr<cv::Vec2f>(row), maps.normals.ptr<cv::Vec3f>(row), width,
              scratch.cosines.data());
  const float* ratio = lamp.out->ratio.ptr<float>(row);
  const std::uint8_t* known = scratch.known.data();
  part.no_normal += compare_pixels(
      width, scratch.cosines.data(), lamp.image->value.ptr<float>(row),
      lamp.image->valid.ptr<std::uint8_t>(row), maps.albedo.ptr<float>(row),
      maps.valid.ptr<std::uint8_t>(row), lamp.out->ratio.ptr<float>(row),
      lamp.out->attached.ptr<std::uint8_t>(row), lamp.out->valid.ptr<std::uint8_t>(row),
      scratch.known.data(), float_at_or_below(params.attached_max_cosine),
      static_cast<float>(params.ratio_range));
  const RatioKnownRow has_ratio{lamp.image->valid.ptr<std::uint8_t>(row),
                                maps.valid.ptr<std::uint8_t>(row),
                                lamp.out->attached.ptr<std::uint8_t>(row)};
  std::int32_t* bins = scratch.bins.data();
  const int fine_bins = part.fine.bins();
  ratio_bins(width, ratio, has_ratio, part.fine.top(), part.fine.scale(), fine_bins, bins);
  const bool also_median = !part.median_from_fine();
  // FirstPassSums::add, with the percentile's bin worked out above and the
  // stats of the row kept apart: the largest value in four lanes, so that
  // each comparison does not wait for the one before (the same maximum).
  MaskedStats row_stats;
  std::array<float, 4> largest;
  largest.fill(row_stats.largest);
  for (int col = 0; col < width; ++col) {
    if (!known[col])
      continue;
    const float r = ratio[col];
    if (also_median)
      part.ratios.add(r);
    ++row_stats.total;
    row_stats.below += r < 0.0F ? 1 : 0;
    float& lane = largest[static_cast<size_t>(col & 3)];
    lane = r > lane ? r : lane;
    if (bins[col] < fine_bins)
      part.fine.add_to_bin(bins[col]);
  }
  for (const float lane : largest)
    row_stats.largest = lane > row_stats.largest ? lane : row_stats.largest;
  part.known += row_stats.total;
  part.stats.merge(row_stats);
}

// Every lamp's counts, one worker's share.
struct AllLampSums {
  std::vector<FirstPassSums> lamps;
  AllLampSums empty_like() const {
    AllLampSums out;
    for (const FirstPassSums& lamp : lamps)
      out.lamps.push_back(lamp.empty_like());
    return out;
  }
  void merge(const AllLampSums& other) {
    for (size_t k = 0; k < lamps.size(); ++k)
      lamps[k].merge(other.lamps[k]);
  }
};

}  // namespace

void predict_and_compare(const std::vector<FirstPassLamp>& lamps, const NormalMaps& maps,
                         const cv::Mat& world_mm, const ShadowParams& params) {
  AllLampSums total;
  for (const FirstPassLamp& lamp : lamps)
    total.lamps.push_back(lamp.sums->empty_like());
  parallel_rows(world_mm.rows, total, [&](const cv::Range& rows, AllLampSums& part) {
    // A few rows at a time, lamp after lamp: the rows' shared inputs stay in
    // the L2 cache for every lamp, while each lamp's histograms stay in L1
    // for several rows.
    constexpr int kRowsPerBlock = 4;
    RowScratch scratch(world_mm.cols);
    for (int block = rows.start; block < rows.end; block += kRowsPerBlock) {
      const int block_end = std::min(rows.end, block + kRowsPerBlock);
      for (size_t k = 0; k < lamps.size(); ++k) {
        for (int row = block; row < block_end; ++row)
          compare_row(lamps[k], maps, world_mm, params, row, scratch, part.lamps[k]);
      }
    }
  });
  for (size_t k = 0; k < lamps.size(); ++k)
    lamps[k].sums->merge(total.lamps[k]);
}

namespace {

void bins_of_row(int width, const float* __restrict ratio, const std::uint8_t* __restrict image_ok,
                 const std::uint8_t* __restrict normal_ok, const std::uint8_t* __restrict attached,
                 double top, double scale, int bins, std::int32_t* __restrict out) {
  for (int col = 0; col < width; ++col) {
    const double v = ratio[col];
    // Bitwise, not short-circuit: no branches. UniformHistogram::add counts
    // a NaN too (neither below 0 nor at or above the top).
    const std::int32_t counted = (image_ok[col] != 0) & (normal_ok[col] != 0) &
                                 (attached[col] == 0) & !((v < 0.0) | (v >= top));
    // Only values in [0, top) are converted (a NaN as 0: bin 0, as cvFloor
    // gives it), so t >= 0 and truncation is cvFloor.
    const double inside = ((v >= 0.0) & (v < top)) ? v : 0.0;
    const int truncated = static_cast<int>(inside * scale);
    const int bin = truncated > bins - 1 ? bins - 1 : truncated;
    out[col] = counted ? bin : bins;
  }
}

}  // namespace

void ratio_bins(int width, const float* ratio, const RatioKnownRow& known, double top, double scale,
                int bins, std::int32_t* out) {
  bins_of_row(width, ratio, known.image_ok, known.normal_ok, known.attached, top, scale, bins, out);
}

float float_at_or_above(double t) {
  float f = static_cast<float>(t);
  if (static_cast<double>(f) < t)
    f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

namespace {

int mark_cast_pixels(int width, const float* __restrict ratio,
                     const std::uint8_t* __restrict image_ok,
                     const std::uint8_t* __restrict normal_ok,
                     const std::uint8_t* __restrict attached, const float* __restrict value,
                     std::uint8_t* __restrict cast, std::uint8_t* __restrict grazing,
                     const CastRowLimits limits) {
  int grazing_count = 0;
  for (int col = 0; col < width; ++col) {
    const std::uint8_t known = (image_ok[col] != 0) & (normal_ok[col] != 0) & (attached[col] == 0);
    const std::uint8_t dark_ratio = known & (ratio[col] < limits.ratio_below);
    const std::uint8_t test_grazing =
        known & (dark_ratio == 0) & limits.grazing & (ratio[col] < limits.grazing_below);
    // Pixels without a normal by grey level (bitwise, as the masks were
    // combined before).
    const std::uint8_t no_normal = (image_ok[col] & ~normal_ok[col]) != 0;
    const std::uint8_t dark_grey = (known == 0) & no_normal & (value[col] < limits.grey_below);
    cast[col] = (dark_ratio | dark_grey) & (attached[col] == 0);
    grazing[col] = test_grazing;
    grazing_count += test_grazing;
  }
  return grazing_count;
}

}  // namespace

int mark_cast_row(int width, const CastRowInputs& in, const CastRowLimits& limits,
                  std::uint8_t* cast, std::uint8_t* grazing) {
  return mark_cast_pixels(width, in.ratio, in.image_ok, in.normal_ok, in.attached, in.value, cast,
                          grazing, limits);
}

}  // namespace horizon::pipeline::detail
