#include "horizon/pipeline/shadows.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "horizon/pipeline/geometry.hpp"

namespace horizon::pipeline {
namespace {

constexpr std::uint8_t kOn = 255;

// Fills ratio, attached and the mask of pixels whose ratio is meaningful.
void predict_and_compare(const CorrectedImage& image, const NormalMaps& maps,
                         const cv::Vec3d& lamp_mm, const cv::Matx33d& px_to_mm,
                         const ShadowParams& params, LampShadows& out, cv::Mat& has_ratio,
                         cv::Mat& cosines) {
  const cv::Size size = image.value.size();
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const float* value = image.value.ptr<float>(row);
      const std::uint8_t* image_ok = image.valid.ptr<std::uint8_t>(row);
      const cv::Vec3f* normal = maps.normals.ptr<cv::Vec3f>(row);
      const float* albedo = maps.albedo.ptr<float>(row);
      const std::uint8_t* normal_ok = maps.valid.ptr<std::uint8_t>(row);
      float* ratio = out.ratio.ptr<float>(row);
      std::uint8_t* attached = out.attached.ptr<std::uint8_t>(row);
      std::uint8_t* known = has_ratio.ptr<std::uint8_t>(row);
      float* cosine_out = cosines.ptr<float>(row);
      for (int col = 0; col < size.width; ++col) {
        if (!image_ok[col] || !normal_ok[col])
          continue;
        const cv::Point2d p = pixel_to_world(px_to_mm, col, row);
        const LampRay ray = lamp_ray(lamp_mm, static_cast<float>(p.x), static_cast<float>(p.y));
        const float cosine = normal[col].dot(ray.direction);
        if (cosine <= params.attached_max_cosine) {
          attached[col] = kOn;
          continue;
        }
        cosine_out[col] = cosine;
        const float predicted = albedo[col] * cosine;
        ratio[col] = std::min(value[col] / predicted, static_cast<float>(params.ratio_range));
        known[col] = kOn;
      }
    }
  });
}

// The median of the masked values within [0, top), to 1/4096 of `top`
// (cv::calcHist is fast on large images; sorting them is not); -1 when fewer
// than `at_least` values are masked.
double masked_median(const cv::Mat& values, const cv::Mat& mask, double top, double at_least) {
  cv::Mat hist;
  const int channels[] = {0};
  constexpr int kBins = 4096;
  const int sizes[] = {kBins};
  const float range[] = {0.0F, static_cast<float>(top)};
  const float* ranges[] = {range};
  cv::calcHist(&values, 1, channels, mask, hist, 1, sizes, ranges);
  const double total = cv::sum(hist)[0];
  if (total <= 0.0 || total < at_least)
    return -1.0;
  double seen = 0.0;
  for (int i = 0; i < kBins; ++i) {
    seen += hist.at<float>(i);
    if (seen >= 0.5 * total)
      return (i + 0.5) * top / kBins;
  }
  return top;
}

// The lit level (the median ratio: 1 when the normals fit) and the light that
// reaches shadows (stray light and interreflection, in units of the albedo:
// the median of ratio x n.l over pixels clearly in shadow while facing the
// lamp). Without enough such pixels the ambient is unknown (negative).
void measure_levels(const cv::Mat& ratio, const cv::Mat& has_ratio, const cv::Mat& cosines,
                    const ShadowParams& params, LampShadows& out) {
  const double known = cv::countNonZero(has_ratio);
  const double lit = masked_median(ratio, has_ratio, params.ratio_range, 1.0);
  out.lit_level = lit > 0.0 ? lit : 1.0;
  const cv::Mat in_shadow =
      has_ratio & (cosines >= params.ambient_min_cosine) & (ratio < 0.5 * out.lit_level);
  out.ambient = masked_median(ratio.mul(cosines), in_shadow, out.lit_level,
                              std::max(1.0, params.min_shadow_fraction * known));
}

// The paper's histogram minimisation on the ratio when it finds a clear,
// plausible valley. Otherwise halfway between the lit level and the shadow
// level of a pixel that sees the lamp at the bench's typical n . l of
// cos 45 degrees, or `fallback_ratio` of the lit level when the ambient is
// unknown.
void choose_ratio_threshold(const cv::Mat& has_ratio, const ShadowParams& params,
                            LampShadows& out) {
  out.ratio_histogram = histogram_threshold(out.ratio, has_ratio, params.ratio_histogram);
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
cv::Mat dark_by_ratio(const LampShadows& out, const cv::Mat& has_ratio, const cv::Mat& cosines,
                      const ShadowParams& params) {
  cv::Mat dark = cv::Mat::zeros(out.ratio.size(), CV_8UC1);
  const double cap = params.max_grazing_threshold * out.lit_level;
  cv::parallel_for_(cv::Range(0, dark.rows), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const float* r = out.ratio.ptr<float>(row);
      const float* c = cosines.ptr<float>(row);
      const std::uint8_t* ok = has_ratio.ptr<std::uint8_t>(row);
      std::uint8_t* d = dark.ptr<std::uint8_t>(row);
      for (int col = 0; col < dark.cols; ++col) {
        if (!ok[col])
          continue;
        double threshold = out.ratio_threshold;
        if (out.ambient > 0.0) {
          const double grazing = 0.5 * (out.lit_level + out.ambient / c[col]);
          threshold = std::max(threshold, std::min(grazing, cap));
        }
        d[col] = r[col] < threshold ? kOn : 0;
      }
    }
  });
  return dark;
}

// Cast shadow without the connected regions smaller than `min_area`.
cv::Mat drop_small_regions(const cv::Mat& mask, int min_area) {
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<std::uint8_t> keep(static_cast<size_t>(count), 0);
  for (int label = 1; label < count; ++label) {
    keep[static_cast<size_t>(label)] = stats.at<int>(label, cv::CC_STAT_AREA) >= min_area ? kOn : 0;
  }
  cv::Mat out(mask.size(), CV_8UC1);
  for (int row = 0; row < mask.rows; ++row) {
    const int* label = labels.ptr<int>(row);
    std::uint8_t* o = out.ptr<std::uint8_t>(row);
    for (int col = 0; col < mask.cols; ++col)
      o[col] = keep[static_cast<size_t>(label[col])];
  }
  return out;
}

}  // namespace

LampShadows detect_shadows(const CorrectedImage& image, const NormalMaps& maps,
                           const cv::Vec3d& lamp_mm, const cv::Matx33d& px_to_mm,
                           const ShadowParams& params) {
  const cv::Size size = image.value.size();
  if (maps.normals.size() != size || maps.albedo.size() != size || maps.valid.size() != size) {
    throw std::invalid_argument("shadow detection needs normal maps the size of the image");
  }
  LampShadows out;
  out.ratio = cv::Mat::zeros(size, CV_32FC1);
  out.attached = cv::Mat::zeros(size, CV_8UC1);
  cv::Mat has_ratio = cv::Mat::zeros(size, CV_8UC1);
  cv::Mat cosines = cv::Mat::zeros(size, CV_32FC1);
  predict_and_compare(image, maps, lamp_mm, px_to_mm, params, out, has_ratio, cosines);
  measure_levels(out.ratio, has_ratio, cosines, params, out);
  choose_ratio_threshold(has_ratio, params, out);

  // Without a normal (too few lamps lit the pixel, so it is mostly in shadow
  // anyway) the paper's grey-level threshold decides.
  const cv::Mat no_normal = image.valid & ~maps.valid;
  if (cv::countNonZero(no_normal) > 0)
    out.grey = histogram_threshold(image.value, image.valid, params.grey_histogram);
  const cv::Mat dark_by_grey = no_normal & (image.value < out.grey.value);
  out.valid = has_ratio | out.attached | no_normal;
  out.shadow = dark_by_ratio(out, has_ratio, cosines, params) | dark_by_grey | out.attached;
  out.cast = drop_small_regions(out.shadow & ~out.attached, params.min_cast_area_px);
  out.shadow = out.cast | out.attached;
  return out;
}

}  // namespace horizon::pipeline
