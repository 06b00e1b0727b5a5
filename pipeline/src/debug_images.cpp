#include "horizon/pipeline/debug_images.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace horizon::pipeline {
namespace {

const cv::Vec3b kCast(40, 40, 230);       // BGR red
const cv::Vec3b kAttached(230, 120, 40);  // BGR blue

// The corrected image as 8-bit grey: 1.0 (white reference at normal
// incidence) at about 80% of full scale.
cv::Mat grey_of(const CorrectedImage& image) {
  cv::Mat grey;
  image.value.convertTo(grey, CV_8UC1, 200.0);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

cv::Mat threshold_plot(const LampShadows& s) {
  const int width = 512, height = 200;
  cv::Mat plot(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const std::vector<double>& h = s.ratio_histogram.smoothed;
  if (h.empty() || s.ratio_histogram.bin_width <= 0.0)
    return plot;
  // Square-root scale, so the small shadow mode shows beside the lit one.
  const double top = std::sqrt(*std::max_element(h.begin(), h.end()));
  const double range = s.ratio_histogram.bin_width * static_cast<double>(h.size());
  for (size_t i = 0; i < h.size(); ++i) {
    const int x0 = static_cast<int>(static_cast<double>(i) * width / h.size());
    const int x1 = static_cast<int>(static_cast<double>(i + 1) * width / h.size());
    const int bar = top > 0 ? static_cast<int>(std::sqrt(h[i]) / top * (height - 10)) : 0;
    cv::rectangle(plot, {x0, height - bar}, {std::max(x0, x1 - 1), height - 1},
                  cv::Scalar(90, 90, 90), cv::FILLED);
  }
  const int x = static_cast<int>(s.ratio_threshold / range * width);
  cv::line(plot, {x, 0}, {x, height - 1}, cv::Scalar(40, 40, 230), 2);
  return plot;
}

cv::Mat labels(const CorrectedImage& image, const LampShadows& s) {
  cv::Mat out = grey_of(image);
  out.setTo(kCast, s.cast);
  out.setTo(kAttached, s.attached);
  return out;
}

cv::Mat ridge_colours(const CorrectedImage& image, const LampRidges& r, double highest_mm) {
  cv::Mat out = grey_of(image) * 0.4;
  cv::Mat scaled;
  r.height_mm.convertTo(scaled, CV_8UC1, highest_mm > 0 ? 255.0 / highest_mm : 0.0);
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_JET);
  colour.copyTo(out, r.ridge);
  return out;
}

double highest_ridge_mm(const PipelineResult& result) {
  double highest = 0.0;
  for (const LampRidges& r : result.ridges) {
    double h = 0.0;
    cv::minMaxLoc(r.height_mm, nullptr, &h);
    highest = std::max(highest, h);
  }
  return highest;
}

}  // namespace

std::vector<DebugImage> debug_images(const PipelineResult& result) {
  std::vector<DebugImage> images;
  const double highest = highest_ridge_mm(result);
  for (size_t k = 0; k < result.shadows.size(); ++k) {
    const std::string& lamp = result.lamp_names[k];
    const LampShadows& s = result.shadows[k];
    images.push_back({lamp + "-threshold.png", threshold_plot(s)});
    images.push_back({lamp + "-shadow.png", s.shadow.clone()});
    images.push_back({lamp + "-labels.png", labels(result.corrected[k], s)});
    if (k < result.ridges.size()) {
      images.push_back(
          {lamp + "-ridges.png", ridge_colours(result.corrected[k], result.ridges[k], highest)});
    }
  }
  return images;
}

nlohmann::json debug_summary(const PipelineResult& result) {
  nlohmann::json lamps = nlohmann::json::object();
  for (size_t k = 0; k < result.shadows.size(); ++k) {
    const LampShadows& s = result.shadows[k];
    nlohmann::json lamp = {
        {"ratio_threshold", s.ratio_threshold},
        {"ratio_threshold_from_histogram", s.ratio_from_histogram},
        {"grey_threshold", s.grey.value},
        {"grey_threshold_from_histogram", s.grey.from_histogram},
        {"shadow_pixels", cv::countNonZero(s.shadow)},
        {"cast_pixels", cv::countNonZero(s.cast)},
        {"attached_pixels", cv::countNonZero(s.attached)},
    };
    if (k < result.ridges.size()) {
      lamp["ridge_candidates"] = result.ridges[k].candidates;
      lamp["ridge_pixels"] = result.ridges[k].accepted;
    }
    lamps[result.lamp_names[k]] = lamp;
  }
  nlohmann::json summary = {{"lamps", lamps},
                            {"ridge_colour_scale_mm", {0.0, highest_ridge_mm(result)}}};
  if (!result.height.height_mm.empty()) {
    const HeightField& h = result.height;
    summary["height_field"] = {{"anchors", h.anchors},
                               {"denied", h.denied},
                               {"bounds", h.bounds},
                               {"held", h.held},
                               {"iterations", h.iterations}};
  }
  return summary;
}

}  // namespace horizon::pipeline
