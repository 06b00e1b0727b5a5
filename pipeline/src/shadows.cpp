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
                         const ShadowParams& params, LampShadows& out, cv::Mat& has_ratio) {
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
        const float predicted = albedo[col] * cosine;
        ratio[col] = std::min(value[col] / predicted, static_cast<float>(params.ratio_range));
        known[col] = kOn;
      }
    }
  });
}

// Without a clear shadow mode, the decision boundary halfway between the lit
// level (the median ratio, 1 when the normals fit) and this image's shadow
// level (the median ratio of the pixels darker than half the lit level): a
// pixel half covered by shadow sits there, and stray light and
// interreflection, which raise the shadow level, move it up with them.
double midpoint_threshold(const cv::Mat& ratio, const cv::Mat& has_ratio,
                          const ShadowParams& params) {
  std::vector<float> all;
  all.reserve(ratio.total());
  for (int row = 0; row < ratio.rows; ++row) {
    const float* r = ratio.ptr<float>(row);
    const std::uint8_t* ok = has_ratio.ptr<std::uint8_t>(row);
    for (int col = 0; col < ratio.cols; ++col) {
      if (ok[col])
        all.push_back(r[col]);
    }
  }
  if (all.empty())
    return params.fallback_ratio;
  auto median = [](std::vector<float>& v) {
    const auto middle = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), middle, v.end());
    return static_cast<double>(*middle);
  };
  const double lit = median(all);
  std::vector<float> dark;
  for (const float r : all) {
    if (r < 0.5 * lit)
      dark.push_back(r);
  }
  if (static_cast<double>(dark.size()) <
      params.min_shadow_fraction * static_cast<double>(all.size()))
    return params.fallback_ratio * lit;
  return 0.5 * (lit + median(dark));
}

// The ratio threshold: the paper's histogram minimisation on the ratio, kept
// only within the plausible bounds, else the fallback.
void choose_ratio_threshold(const cv::Mat& has_ratio, const ShadowParams& params,
                            LampShadows& out) {
  out.ratio_histogram = histogram_threshold(out.ratio, has_ratio, params.ratio_histogram);
  const ShadowThreshold& t = out.ratio_histogram;
  out.ratio_from_histogram =
      t.from_histogram && t.value >= params.min_ratio && t.value <= params.max_ratio;
  out.ratio_threshold =
      out.ratio_from_histogram ? t.value : midpoint_threshold(out.ratio, has_ratio, params);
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
  predict_and_compare(image, maps, lamp_mm, px_to_mm, params, out, has_ratio);
  choose_ratio_threshold(has_ratio, params, out);

  // Without a normal (too few lamps lit the pixel, so it is mostly in shadow
  // anyway) the paper's grey-level threshold decides.
  const cv::Mat no_normal = image.valid & ~maps.valid;
  out.grey = histogram_threshold(image.value, image.valid, params.grey_histogram);
  const cv::Mat dark_by_ratio = has_ratio & (out.ratio < out.ratio_threshold);
  const cv::Mat dark_by_grey = no_normal & (image.value < out.grey.value);
  out.valid = has_ratio | out.attached | no_normal;
  out.shadow = dark_by_ratio | dark_by_grey | out.attached;
  out.cast = drop_small_regions(out.shadow & ~out.attached, params.min_cast_area_px);
  out.shadow = out.cast | out.attached;
  return out;
}

}  // namespace horizon::pipeline
