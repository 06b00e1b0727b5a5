#include "horizon/pipeline/shadows.hpp"

#include <algorithm>
#include <cstdint>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <utility>
#include <vector>

#include "horizon/pipeline/geometry.hpp"
#include "regions.hpp"
#include "shadow_evidence.hpp"
#include "shadow_first_pass.hpp"
#include "threshold_parts.hpp"
#include "uniform_histogram.hpp"

namespace horizon::pipeline {
namespace {

constexpr std::uint8_t kOn = 255;

using detail::FirstPassSums;
using detail::kMedianBins;
using detail::parallel_rows;
using detail::predict_and_compare;
using detail::Work;

// The median of a histogram's values over [0, top) (bin centres, to
// 1/bins of `top`); -1 when fewer than `at_least` values fell in it.
double histogram_median(const detail::UniformHistogram& hist, double top, double at_least) {
  const double total = static_cast<double>(hist.total());
  if (total <= 0.0 || total < at_least)
    return -1.0;
  double seen = 0.0;
  for (int i = 0; i < hist.bins(); ++i) {
    seen += static_cast<double>(hist[i]);
    if (seen >= 0.5 * total)
      return (i + 0.5) * top / hist.bins();
  }
  return top;
}

// The ambient's histogram and the ratio threshold's (over [0, ratio_top)).
struct AmbientSums {
  AmbientSums(double lit_level, int ratio_bins, double ratio_top)
      : top(lit_level),
        ratios_top(ratio_top),
        values(kMedianBins, top),
        ratios(ratio_bins, ratio_top) {}
  AmbientSums empty_like() const { return {top, ratios.bins(), ratios_top}; }
  void merge(const AmbientSums& other) {
    values.merge(other.values);
    ratios.merge(other.ratios);
  }
  double top;
  double ratios_top;
  detail::UniformHistogram values;
  detail::UniformHistogram ratios;
};

// The top of the ratio threshold's histogram (histogram_threshold's
// percentile), from the first pass's counts; 0 when there is none.
double ratio_histogram_top(const Work& work, const FirstPassSums& first,
                           const ShadowThresholdParams& params, const cv::Mat& ratio) {
  const double fine_top = detail::fine_top(first.stats);
  if (first.stats.total == 0 || fine_top <= 0.0)
    return 0.0;
  if (fine_top == FirstPassSums::guessed_fine_top(first.range))
    return detail::value_at_percentile(first.fine, first.stats, params.range_percentile);
  // The largest ratio is below the clamp: its histogram in a pass of its own.
  detail::UniformHistogram fine(detail::kFineBins, fine_top);
  for (int row = 0; row < ratio.rows; ++row) {
    const float* r = ratio.ptr<float>(row);
    const std::uint8_t* ok = work.has_ratio.ptr<std::uint8_t>(row);
    for (int col = 0; col < ratio.cols; ++col) {
      if (ok[col])
        fine.add(r[col]);
    }
  }
  return detail::value_at_percentile(fine, first.stats, params.range_percentile);
}

// The lit level (the median ratio: 1 when the normals fit) and the light that
// reaches shadows (stray light and interreflection, in units of the albedo:
// the median of ratio x n.l over pixels clearly in shadow while facing the
// lamp). Without enough such pixels the ambient is unknown (negative). The
// same pass counts the ratio threshold's histogram, returned.
detail::UniformHistogram measure_levels(const Work& work, const FirstPassSums& first,
                                        const ShadowParams& params, double ratio_top,
                                        LampShadows& out) {
  const double known = static_cast<double>(first.known);
  const double lit = histogram_median(first.ratios, params.ratio_range, 1.0);
  out.lit_level = lit > 0.0 ? lit : 1.0;
  // Thresholds compared in float, as cv::compare compares a float image
  // with a scalar.
  const auto min_cosine = static_cast<float>(params.ambient_min_cosine);
  const auto dark = static_cast<float>(0.5 * out.lit_level);
  AmbientSums sums(out.lit_level, params.ratio_histogram.bins, ratio_top);
  const bool count_ratios = ratio_top > 0.0;
  parallel_rows(out.ratio.rows, sums, [&](const cv::Range& rows, AmbientSums& part) {
    for (int row = rows.start; row < rows.end; ++row) {
      const float* r = out.ratio.ptr<float>(row);
      const std::uint8_t* ok = work.has_ratio.ptr<std::uint8_t>(row);
      for (int col = 0; col < out.ratio.cols; ++col) {
        if (!ok[col])
          continue;
        if (count_ratios)
          part.ratios.add(r[col]);
        if (!(r[col] < dark))
          continue;
        const float c = work.cosine(row, col);
        if (c >= min_cosine)
          part.values.add(r[col] * c);
      }
    }
  });
  out.ambient = histogram_median(sums.values, out.lit_level,
                                 std::max(1.0, params.min_shadow_fraction * known));
  return sums.ratios;
}

// The paper's histogram minimisation on the ratio when it finds a clear,
// plausible valley. Otherwise halfway between the lit level and the shadow
// level of a pixel that sees the lamp at the bench's typical n . l of
// cos 45 degrees, or `fallback_ratio` of the lit level when the ambient is
// unknown. The histogram is histogram_threshold's, counted in the passes
// above (the same threshold as histogram_threshold(ratio, has_ratio)).
void choose_ratio_threshold(const FirstPassSums& first, const detail::UniformHistogram& ratios,
                            double ratio_top, const ShadowParams& params, LampShadows& out) {
  out.ratio_histogram =
      ratio_top > 0.0
          ? detail::threshold_from_histogram(ratios, ratio_top, first.stats, params.ratio_histogram)
          : ShadowThreshold{};
  const ShadowThreshold& t = out.ratio_histogram;
  out.ratio_from_histogram =
      t.from_histogram && t.value >= params.min_ratio && t.value <= params.max_ratio;
  if (out.ratio_from_histogram)
    out.ratio_threshold = t.value;
  else if (out.ambient >= 0.0)
    out.ratio_threshold = 0.5 * (out.lit_level + out.ambient / std::sqrt(0.5));
  else
    out.ratio_threshold = params.fallback_ratio * out.lit_level;
}

// Per pixel, the shadow test: below the image's threshold or, where the lamp
// grazes the surface, below halfway between the lit level and what the
// ambient alone gives at that n . l. There the ambient is a large part of what
// a lit pixel shows, so a single threshold on the ratio would miss the shadow.
// Pixels without a normal are dark below the grey-level threshold. Writes the
// dark pixels that are not attached (the cast candidates) as 1 into `cast`.
void mark_cast_candidates(const CorrectedImage& image, const NormalMaps& maps, const Work& work,
                          const ShadowParams& params, LampShadows& out) {
  const double cap = params.max_grazing_threshold * out.lit_level;
  const auto grey = static_cast<float>(out.grey.value);
  cv::parallel_for_(cv::Range(0, out.ratio.rows), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const float* r = out.ratio.ptr<float>(row);
      const std::uint8_t* ok = work.has_ratio.ptr<std::uint8_t>(row);
      const float* value = image.value.ptr<float>(row);
      const std::uint8_t* image_ok = image.valid.ptr<std::uint8_t>(row);
      const std::uint8_t* normal_ok = maps.valid.ptr<std::uint8_t>(row);
      const std::uint8_t* attached = out.attached.ptr<std::uint8_t>(row);
      std::uint8_t* cast = out.cast.ptr<std::uint8_t>(row);
      for (int col = 0; col < out.ratio.cols; ++col) {
        bool dark = false;
        if (ok[col]) {
          // Below the image's threshold a pixel is dark whatever its n . l;
          // at or above the cap it is lit whatever its n . l.
          dark = r[col] < out.ratio_threshold;
          if (!dark && out.ambient > 0.0 && r[col] < cap) {
            const double grazing = 0.5 * (out.lit_level + out.ambient / work.cosine(row, col));
            dark = r[col] < std::max(out.ratio_threshold, std::min(grazing, cap));
          }
        } else if ((image_ok[col] & ~normal_ok[col]) != 0) {
          dark = value[col] < grey;
        }
        cast[col] = dark && !attached[col] ? 1 : 0;
      }
    }
  });
}

// Cast shadow without the 8-connected regions smaller than `min_area`: the
// candidates (1) become 255 or 0 by region.
void drop_small_regions(cv::Mat& cast, int min_area) {
  const detail::Regions regions = detail::label_regions(cast);
  std::vector<std::uint8_t> value(regions.area.size(), 0);
  for (std::size_t label = 1; label < value.size(); ++label) {
    value[label] = regions.area[label] >= min_area ? kOn : 0;
  }
  detail::paint_regions(regions, value, cast);
}

}  // namespace

LampShadows detect_shadows(const CorrectedImage& image, const NormalMaps& maps,
                           const cv::Vec3d& lamp_mm, const cv::Matx33d& px_to_mm,
                           const ShadowParams& params) {
  return detect_shadows(image, maps, lamp_mm, world_positions(px_to_mm, image.value.size()),
                        params);
}

LampShadows detect_shadows(const CorrectedImage& image, const NormalMaps& maps,
                           const cv::Vec3d& lamp_mm, const cv::Mat& world_mm,
                           const ShadowParams& params) {
  const cv::Size size = image.value.size();
  if (world_mm.size() != size || world_mm.type() != CV_32FC2)
    throw std::invalid_argument("shadow detection needs a CV_32FC2 world position per pixel");
  if (maps.normals.size() != size || maps.albedo.size() != size || maps.valid.size() != size) {
    throw std::invalid_argument("shadow detection needs normal maps the size of the image");
  }
  LampShadows out;
  // Every pixel of these is written by the passes below.
  out.ratio.create(size, CV_32FC1);
  out.attached.create(size, CV_8UC1);
  out.valid.create(size, CV_8UC1);
  out.cast.create(size, CV_8UC1);
  Work work;
  work.has_ratio.create(size, CV_8UC1);
  work.world_mm = &world_mm;
  work.maps = &maps;
  work.lamp_mm = lamp_mm;
  FirstPassSums first(params.ratio_range);
  predict_and_compare(image, maps, lamp_mm, world_mm, params, out, work, first);
  first.finish();
  const double ratio_top = ratio_histogram_top(work, first, params.ratio_histogram, out.ratio);
  const detail::UniformHistogram ratios = measure_levels(work, first, params, ratio_top, out);
  choose_ratio_threshold(first, ratios, ratio_top, params, out);

  // Without a normal (too few lamps lit the pixel, so it is mostly in shadow
  // anyway) the paper's grey-level threshold decides.
  if (first.no_normal > 0)
    out.grey = histogram_threshold(image.value, image.valid, params.grey_histogram);
  mark_cast_candidates(image, maps, work, params, out);
  drop_small_regions(out.cast, params.min_cast_area_px);
  // Grazing light: each shadow grown toward the lamp up to where the light's
  // path grazes the occluder (shadow_evidence.hpp).
  if (params.grazing.grow_to_terminator) {
    const cv::Mat seeds = out.cast | out.attached;
    detail::grow_to_terminator(image, maps, world_mm, lamp_mm, out.ambient, params.grazing, seeds,
                               out.cast);
  }
  out.shadow = out.cast | out.attached;
  return out;
}

}  // namespace horizon::pipeline
