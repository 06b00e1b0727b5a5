// A coin and carved letters: the relief of the issue-15 presets.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "canvas.hpp"
#include "horizon/sim/sensor.hpp"

namespace horizon::sim::detail {

namespace {

// The design's motif: a few seeded plane waves, thresholded softly into
// plateaus with sloping sides, as a die's low relief.
struct Motif {
  std::vector<cv::Vec4d> waves;  // direction x, y (per mm), phase, weight

  explicit Motif(std::uint64_t seed) {
    cv::RNG rng(seed);
    for (int k = 0; k < 6; ++k) {
      const double angle = rng.uniform(0.0, std::numbers::pi);
      const double frequency = 2.0 * std::numbers::pi / rng.uniform(3.0, 7.0);
      waves.emplace_back(frequency * std::cos(angle), frequency * std::sin(angle),
                         rng.uniform(0.0, 2.0 * std::numbers::pi), 1.0);
    }
  }

  double at(cv::Point2d p) const {
    double sum = 0.0;
    for (const cv::Vec4d& w : waves) {
      sum += std::cos(w[0] * p.x + w[1] * p.y + w[2]);
    }
    return std::clamp((sum / std::sqrt(3.0) - 0.3) / 0.6, 0.0, 1.0);
  }
};

double star_relief(cv::Point2d p, double ring_radius, double star_radius) {
  double best = 0.0;
  for (int k = 0; k < 12; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 12.0;
    const double d = std::hypot(p.x - ring_radius * std::sin(a), p.y - ring_radius * std::cos(a));
    if (d < star_radius) {
      best = std::max(best, 0.5 * (1.0 + std::cos(std::numbers::pi * d / star_radius)));
    }
  }
  return best;
}

float coin_height(const Coin& coin, const Motif& motif, double x, double y) {
  const cv::Point2d p = to_local(coin.at, x, y);
  const double r = std::hypot(p.x, p.y);
  const double edge = coin.radius_mm - coin.bevel_mm;
  if (r > coin.radius_mm) {
    return kOutside;
  }
  if (r > edge) {
    return static_cast<float>(coin.thickness_mm - (r - edge));  // the 45-degree bevel
  }
  const double field_radius = edge - coin.rim_width_mm;
  if (r > field_radius) {
    return static_cast<float>(coin.thickness_mm);  // the rim
  }
  const double field = coin.thickness_mm - coin.rim_height_mm;
  const double design = r < 0.62 * field_radius ? motif.at(p) : 0.0;
  const double stars = star_relief(p, 0.8 * field_radius, 0.07 * field_radius);
  return static_cast<float>(field + coin.relief_mm * std::max(design, stars));
}

// The cut's depth below the surface per raster pixel: a V whose sides reach
// `depth_mm` at the stroke's middle (the distance to the stroke's edge).
cv::Mat letter_depths(const Engraving& engraving, double pixel_mm, cv::Size2d& size_mm) {
  std::vector<std::string> lines;
  std::istringstream text(engraving.text);
  for (std::string line; std::getline(text, line);) {
    lines.push_back(line);
  }
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  int baseline = 0;
  const cv::Size unit = cv::getTextSize("H", font, 1.0, 1, &baseline);
  const double scale = engraving.letter_mm / pixel_mm / unit.height;
  const int stroke = std::max(1, static_cast<int>(std::lround(engraving.stroke_mm / pixel_mm)));
  const int pitch = static_cast<int>(std::lround(1.6 * engraving.letter_mm / pixel_mm));
  int width = 0;
  for (const std::string& line : lines) {
    width = std::max(width, cv::getTextSize(line, font, scale, stroke, &baseline).width);
  }
  const int margin = 2 * stroke;
  const int height = pitch * static_cast<int>(lines.size());
  cv::Mat mask = cv::Mat::zeros(height + 2 * margin, width + 2 * margin, CV_8UC1);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const int line_width = cv::getTextSize(lines[i], font, scale, stroke, &baseline).width;
    const cv::Point origin(margin + (width - line_width) / 2,
                           margin + static_cast<int>(i) * pitch +
                               static_cast<int>(std::lround(1.3 * engraving.letter_mm / pixel_mm)));
    cv::putText(mask, lines[i], origin, font, scale, cv::Scalar(255), stroke, cv::LINE_AA);
  }
  cv::Mat inside = mask > 127;
  cv::Mat distance;
  cv::distanceTransform(inside, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const double slope = engraving.depth_mm / (0.5 * engraving.stroke_mm);
  cv::Mat depth = cv::min(distance * (pixel_mm * slope), engraving.depth_mm);
  size_mm = {mask.cols * pixel_mm, mask.rows * pixel_mm};
  return depth;
}

}  // namespace

void paint_coin(Canvas& canvas, const Coin& coin, const Solid& solid) {
  const Motif motif(coin.seed);
  canvas.paint(
      around(coin.at, coin.radius_mm),
      [&](double x, double y) { return coin_height(coin, motif, x, y); }, solid.combine,
      solid.albedo);
}

void paint_engraving(Canvas& canvas, const Engraving& engraving, const Solid& solid) {
  const double pixel_mm = std::min(canvas.spec.cell_mm, engraving.stroke_mm / 12.0);
  cv::Size2d size_mm;
  const cv::Mat depth = letter_depths(engraving, pixel_mm, size_mm);
  const cv::Rect2d bounds(engraving.center_mm.x - 0.5 * size_mm.width,
                          engraving.center_mm.y - 0.5 * size_mm.height, size_mm.width,
                          size_mm.height);
  const cv::Point2d origin(bounds.x + 0.5 * pixel_mm, bounds.y + bounds.height - 0.5 * pixel_mm);
  canvas.paint(
      bounds,
      [&](double x, double y) {
        const double col = (x - origin.x) / pixel_mm;
        const double row = (origin.y - y) / pixel_mm;
        if (col < 0.0 || row < 0.0 || col > depth.cols - 1 || row > depth.rows - 1) {
          return kOutside;
        }
        const int c0 = std::min(static_cast<int>(col), depth.cols - 2);
        const int r0 = std::min(static_cast<int>(row), depth.rows - 2);
        const double wc = col - c0;
        const double wr = row - r0;
        const float* top = depth.ptr<float>(r0) + c0;
        const float* bottom = depth.ptr<float>(r0 + 1) + c0;
        const double upper = top[0] + wc * (top[1] - top[0]);
        const double lower = bottom[0] + wc * (bottom[1] - bottom[0]);
        return static_cast<float>(-(upper + wr * (lower - upper)));
      },
      solid.combine, solid.albedo);
}

}  // namespace horizon::sim::detail
