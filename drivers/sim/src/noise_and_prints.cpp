// Band-limited noise, printed patterns and height images: everything painted by
// resampling or by albedo only.

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "canvas.hpp"
#include "overloaded.hpp"

namespace horizon::sim::detail {

namespace {

// Sample coordinates in a source raster for every canvas cell of `cells`.
void source_maps(const Canvas& canvas, const cv::Rect& cells, cv::Point2d origin_mm,
                 double pixel_mm, cv::Mat& map_x, cv::Mat& map_y) {
  map_x.create(cells.size(), CV_32FC1);
  map_y.create(cells.size(), CV_32FC1);
  for (int r = 0; r < cells.height; ++r) {
    for (int c = 0; c < cells.width; ++c) {
      const cv::Point2d p = canvas.center_of(cells.y + r, cells.x + c);
      map_x.at<float>(r, c) = static_cast<float>((p.x - origin_mm.x) / pixel_mm);
      map_y.at<float>(r, c) = static_cast<float>((origin_mm.y - p.y) / pixel_mm);
    }
  }
}

cv::Mat noise_lattice(const Noise& noise, cv::Size size) {
  cv::Mat lattice(size, CV_32FC1);
  cv::RNG rng(noise.seed);
  rng.fill(lattice, cv::RNG::NORMAL, 0.0, 1.0);
  return lattice;
}

float checker_albedo(const Checker& checker, double x, double y) {
  const auto i = static_cast<long>(std::floor((x - checker.region_mm.x) / checker.square_mm));
  const auto j = static_cast<long>(std::floor((y - checker.region_mm.y) / checker.square_mm));
  return static_cast<float>((i + j) % 2 == 0 ? checker.dark : checker.light);
}

float stripe_albedo(const Stripes& stripes, double x, double y) {
  const double angle = stripes.angle_deg * std::numbers::pi / 180.0;
  const double across = -x * std::sin(angle) + y * std::cos(angle);
  const auto band = static_cast<long>(std::floor(across / (0.5 * stripes.period_mm)));
  return static_cast<float>(band % 2 == 0 ? stripes.dark : stripes.light);
}

void print_blobs(Canvas& canvas, const TextBlobs& text) {
  cv::RNG rng(text.seed);
  const cv::Rect2d& area = text.region_mm;
  const auto ink = static_cast<float>(text.ink);
  for (double y = area.y + area.height - text.line_pitch_mm; y >= area.y; y -= text.line_pitch_mm) {
    double x = area.x;
    while (x < area.x + area.width) {
      const int glyphs = rng.uniform(2, 9);
      for (int g = 0; g < glyphs && x < area.x + area.width; ++g) {
        const double w = text.glyph_mm * rng.uniform(0.4, 1.0);
        const double h = text.glyph_mm * rng.uniform(0.6, 1.2);
        const cv::Rect2d blob = cv::Rect2d(x, y, w, h) & area;
        canvas.print(blob, [ink](double, double) { return ink; });
        x += w + 0.35 * text.glyph_mm;
      }
      x += 1.2 * text.glyph_mm;
    }
  }
}

}  // namespace

void paint_noise(Canvas& canvas, const Noise& noise) {
  const double spacing = 0.5 * noise.wavelength_mm;
  const cv::Rect2d& region = noise.region_mm;
  const cv::Point2d origin(region.x - 2.0 * spacing, region.y + region.height + 2.0 * spacing);
  const cv::Size size(static_cast<int>(region.width / spacing) + 5,
                      static_cast<int>(region.height / spacing) + 5);
  const cv::Mat lattice = noise_lattice(noise, size);
  const cv::Rect cells = canvas.cells_of(region);
  cv::Mat map_x;
  cv::Mat map_y;
  source_maps(canvas, cells, origin, spacing, map_x, map_y);
  cv::Mat relief;
  cv::remap(lattice, relief, map_x, map_y, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  cv::Scalar mean;
  cv::Scalar stddev;
  cv::meanStdDev(relief, mean, stddev);
  relief = (relief - mean[0]) * (noise.rms_mm / std::max(stddev[0], 1e-9));
  cv::Mat target = canvas.height(cells);
  target += relief;
}

// Zero-mean, unit-RMS band-limited noise on the cells, built as paint_noise's.
cv::Mat unit_noise(const Canvas& canvas, const cv::Rect& cells, const cv::Rect2d& region,
                   double wavelength_mm, std::uint64_t seed) {
  const double spacing = 0.5 * wavelength_mm;
  const cv::Point2d origin(region.x - 2.0 * spacing, region.y + region.height + 2.0 * spacing);
  const cv::Size size(static_cast<int>(region.width / spacing) + 5,
                      static_cast<int>(region.height / spacing) + 5);
  const cv::Mat lattice = noise_lattice(Noise{region, 1.0, wavelength_mm, seed}, size);
  cv::Mat map_x;
  cv::Mat map_y;
  source_maps(canvas, cells, origin, spacing, map_x, map_y);
  cv::Mat noise;
  cv::remap(lattice, noise, map_x, map_y, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  cv::Scalar mean;
  cv::Scalar stddev;
  cv::meanStdDev(noise, mean, stddev);
  return (noise - mean[0]) / std::max(stddev[0], 1e-9);
}

void paint_albedo_noise(Canvas& canvas, const AlbedoNoise& noise);

void paint_print(Canvas& canvas, const Print& print) {
  std::visit(
      Overloaded{
          [&](const Checker& p) {
            canvas.print(p.region_mm, [&](double x, double y) { return checker_albedo(p, x, y); });
          },
          [&](const Stripes& p) {
            canvas.print(p.region_mm, [&](double x, double y) { return stripe_albedo(p, x, y); });
          },
          [&](const TextBlobs& p) { print_blobs(canvas, p); },
          [&](const AlbedoNoise& p) { paint_albedo_noise(canvas, p); },
      },
      print);
}

void paint_height_image(Canvas& canvas, const HeightImage& image) {
  const double half_w = 0.5 * image.heights.cols * image.pixel_mm;
  const double half_h = 0.5 * image.heights.rows * image.pixel_mm;
  const cv::Rect2d bounds(image.center_mm.x - half_w, image.center_mm.y - half_h, 2 * half_w,
                          2 * half_h);
  const cv::Rect cells = canvas.cells_of(bounds);
  cv::Mat map_x;
  cv::Mat map_y;
  // Image pixel centres sit half a pixel inside the bounds.
  source_maps(canvas, cells,
              {bounds.x + 0.5 * image.pixel_mm, bounds.y + bounds.height - 0.5 * image.pixel_mm},
              image.pixel_mm, map_x, map_y);
  cv::Mat heights;
  image.heights.convertTo(heights, CV_32FC1, image.mm_per_unit, image.offset_mm);
  cv::Mat resampled;
  cv::remap(heights, resampled, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  resampled.copyTo(canvas.height(cells));
}

}  // namespace horizon::sim::detail
