#include "horizon/pipeline/shadows.hpp"

#include <algorithm>
#include <cstdint>
#include <deque>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <utility>
#include <vector>

#include "horizon/pipeline/geometry.hpp"
#include "mask_value.hpp"
#include "regions.hpp"
#include "shadow_evidence.hpp"
#include "shadow_first_pass.hpp"
#include "threshold_parts.hpp"
#include "uniform_histogram.hpp"

namespace horizon::pipeline {
namespace {

using detail::kOn;

using detail::FirstPassSums;
using detail::kMedianBins;
using detail::parallel_rows;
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
    const detail::RatioKnownRow ok = work.has_ratio(row);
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
    detail::LaneCounts lanes(part.ratios.bins());
    std::vector<std::int32_t> bins(static_cast<size_t>(out.ratio.cols));
    for (int row = rows.start; row < rows.end; ++row) {
      const float* r = out.ratio.ptr<float>(row);
      const detail::RatioKnownRow ok = work.has_ratio(row);
      if (count_ratios) {
        detail::ratio_bins(out.ratio.cols, r, ok, part.ratios.top(), part.ratios.scale(),
                           part.ratios.bins(), bins.data());
        for (int col = 0; col < out.ratio.cols; ++col)
          lanes.add(bins[static_cast<size_t>(col)], col);
      }
      for (int col = 0; col < out.ratio.cols; ++col) {
        if (!(r[col] < dark) || !ok[col])
          continue;
        const float c = work.cosine(row, col);
        if (c >= min_cosine)
          part.values.add(r[col] * c);
      }
    }
    lanes.move_to(part.ratios);
  });
  out.ambient = histogram_median(sums.values, out.lit_level,
                                 std::max(1.0, params.min_shadow_fraction * known));
  return sums.ratios;
}

// n . l of the level ground at the image centre under the lamp: the sine of
// the lamp's elevation seen from there (0.71 on the standard bench, from
// 0.26 to 0.91 in a dome whose lamps stand at 15 to 65 degrees).
double ground_cosine(const Work& work) {
  const cv::Mat& world = *work.world_mm;
  const cv::Vec2f centre = world.at<cv::Vec2f>(world.rows / 2, world.cols / 2);
  return lamp_ray(work.lamp_mm, centre[0], centre[1]).direction[2];
}

// The paper's histogram minimisation on the ratio when it finds a clear,
// plausible valley. Otherwise halfway between the lit level and the shadow
// level of level ground under this lamp (ground_cosine), or
// `fallback_ratio` of the lit level when the ambient is unknown. The
// histogram is histogram_threshold's, counted in the passes above (the same
// threshold as histogram_threshold(ratio, has_ratio)).
void choose_ratio_threshold(const Work& work, const FirstPassSums& first,
                            const detail::UniformHistogram& ratios, double ratio_top,
                            const ShadowParams& params, LampShadows& out) {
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
    out.ratio_threshold = 0.5 * (out.lit_level + out.ambient / ground_cosine(work));
  else
    out.ratio_threshold = params.fallback_ratio * out.lit_level;
}

// Per pixel, the shadow test: below the image's threshold or, where the lamp
// grazes the surface, below halfway between the lit level and what the
// ambient alone gives at that n . l. There the ambient is a large part of what
// a lit pixel shows, so a single threshold on the ratio would miss the shadow.
// Pixels without a normal are dark below the grey-level threshold. Writes the
// dark pixels that are not attached (the cast candidates) as 1 into `candidates`, else 0.
void mark_cast_candidates(const CorrectedImage& image, const NormalMaps& maps, const Work& work,
                          const ShadowParams& params, const LampShadows& out, cv::Mat& candidates) {
  const double cap = params.max_grazing_threshold * out.lit_level;
  const detail::CastRowLimits limits{detail::float_at_or_above(out.ratio_threshold),
                                     detail::float_at_or_above(cap), out.ambient > 0.0,
                                     static_cast<float>(out.grey.value)};
  cv::parallel_for_(cv::Range(0, out.ratio.rows), [&](const cv::Range& rows) {
    std::vector<std::uint8_t> grazing(static_cast<size_t>(out.ratio.cols));
    for (int row = rows.start; row < rows.end; ++row) {
      const float* r = out.ratio.ptr<float>(row);
      std::uint8_t* cast = candidates.ptr<std::uint8_t>(row);
      const detail::CastRowInputs in{
          r, image.valid.ptr<std::uint8_t>(row), maps.valid.ptr<std::uint8_t>(row),
          out.attached.ptr<std::uint8_t>(row), image.value.ptr<float>(row)};
      if (detail::mark_cast_row(out.ratio.cols, in, limits, cast, grazing.data()) == 0)
        continue;
      // Not below the image's threshold, not at or above the cap: below
      // halfway between the lit level and the ambient at this n . l?
      for (int col = 0; col < out.ratio.cols; ++col) {
        if (!grazing[static_cast<size_t>(col)])
          continue;
        const double level = 0.5 * (out.lit_level + out.ambient / work.cosine(row, col));
        cast[col] = r[col] < std::max(out.ratio_threshold, std::min(level, cap)) ? 1 : 0;
      }
    }
  });
}

// Checks the inputs of one lamp's detection.
void check_shadow_inputs(const CorrectedImage& image, const NormalMaps& maps,
                         const cv::Mat& world_mm) {
  const cv::Size size = image.value.size();
  if (world_mm.size() != size || world_mm.type() != CV_32FC2)
    throw std::invalid_argument("shadow detection needs a CV_32FC2 world position per pixel");
  if (maps.normals.size() != size || maps.albedo.size() != size || maps.valid.size() != size) {
    throw std::invalid_argument("shadow detection needs normal maps the size of the image");
  }
  if (static_cast<double>(image.value.total()) > detail::kMaxHistogramValues)
    throw std::invalid_argument("shadow detection takes images of up to 2^32 - 1 pixels");
}

// One lamp's detection: its first pass's outputs, work and counts. Its work
// points into it, so it stays where it was made.
struct LampDetection {
  LampDetection(const CorrectedImage& image, const NormalMaps& maps, const cv::Vec3d& lamp_mm,
                const cv::Mat& world_mm, const ShadowParams& params)
      : first(params.ratio_range) {
    const cv::Size size = image.value.size();
    // Every pixel of these is written by the first pass.
    out.ratio.create(size, CV_32FC1);
    out.attached.create(size, CV_8UC1);
    out.valid.create(size, CV_8UC1);
    work.image = &image;
    work.attached = &out.attached;
    work.world_mm = &world_mm;
    work.maps = &maps;
    work.lamp_mm = lamp_mm;
  }
  LampDetection(const LampDetection&) = delete;
  LampDetection& operator=(const LampDetection&) = delete;
  detail::FirstPassLamp first_pass(const CorrectedImage& image) {
    return {&image, work.lamp_mm, &out, &first};
  }
  LampShadows out;
  Work work;
  FirstPassSums first;
};

// Everything after the first pass: the thresholds, the cast candidates and
// the small regions dropped.
void finish_detection(const CorrectedImage& image, const NormalMaps& maps,
                      const ShadowParams& params, LampDetection& d) {
  LampShadows& out = d.out;
  d.first.finish();
  const double ratio_top = ratio_histogram_top(d.work, d.first, params.ratio_histogram, out.ratio);
  const detail::UniformHistogram ratios = measure_levels(d.work, d.first, params, ratio_top, out);
  choose_ratio_threshold(d.work, d.first, ratios, ratio_top, params, out);

  // Without a normal (too few lamps lit the pixel, so it is mostly in shadow
  // anyway) the paper's grey-level threshold decides.
  if (d.first.no_normal > 0)
    out.grey = histogram_threshold(image.value, image.valid, params.grey_histogram);
  // The candidates (1) are scratch, kept for the next lamp on this thread
  // (fresh memory costs a page fault per 4 KB); the cast shadow is them
  // without the 8-connected regions smaller than the minimum area.
  thread_local cv::Mat candidates;
  candidates.create(image.value.size(), CV_8UC1);
  mark_cast_candidates(image, maps, d.work, params, out, candidates);
  detail::keep_large_regions(candidates, params.min_cast_area_px, out.cast);
  // Grazing light: each shadow grown toward the lamp up to where the light's
  // path grazes the occluder (shadow_evidence.hpp).
  if (params.grazing.grow_to_terminator) {
    const cv::Mat seeds = out.cast | out.attached;
    detail::grow_to_terminator(d.work, out.ambient, params.grazing, seeds, out.cast);
  }
  out.shadow = out.cast | out.attached;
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
  check_shadow_inputs(image, maps, world_mm);
  LampDetection d(image, maps, lamp_mm, world_mm, params);
  detail::predict_and_compare({d.first_pass(image)}, maps, world_mm, params);
  finish_detection(image, maps, params, d);
  return std::move(d.out);
}

std::vector<LampShadows> detect_shadows(const std::vector<CorrectedImage>& images,
                                        const NormalMaps& maps,
                                        const std::vector<cv::Vec3d>& lamps_mm,
                                        const cv::Mat& world_mm, const ShadowParams& params) {
  if (images.size() != lamps_mm.size())
    throw std::invalid_argument("shadow detection needs one lamp position per image");
  std::deque<LampDetection> detections;  // never moved once made
  std::vector<detail::FirstPassLamp> first;
  for (size_t k = 0; k < images.size(); ++k) {
    check_shadow_inputs(images[k], maps, world_mm);
    detections.emplace_back(images[k], maps, lamps_mm[k], world_mm, params);
    first.push_back(detections.back().first_pass(images[k]));
  }
  detail::predict_and_compare(first, maps, world_mm, params);
  // The rest lamp by lamp, one per worker: its serial parts (histogram
  // merges, region labelling) keep both cores busy that way.
  cv::parallel_for_(cv::Range(0, static_cast<int>(images.size())), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k) {
      const auto lamp = static_cast<size_t>(k);
      finish_detection(images[lamp], maps, params, detections[lamp]);
    }
  });
  std::vector<LampShadows> out;
  out.reserve(images.size());
  for (LampDetection& d : detections)
    out.push_back(std::move(d.out));
  return out;
}

}  // namespace horizon::pipeline
