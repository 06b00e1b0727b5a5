// Rough grounds (foam, felt, paper, stone), woven cloth and albedo noise: the
// fine structure of real targets (docs/sim.md, "Grounds and textures").

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "canvas.hpp"
#include "horizon/sim/sensor.hpp"

namespace horizon::sim {

Ground ground_kind(const std::string& kind, const cv::Rect2d& region_mm, std::uint64_t seed) {
  // Parameters read off close-ups of each material: craft (EVA) foam has
  // round pores 0.2-0.6 mm across; felt a matted, fibrous fuzz; paper almost
  // none; sawn stone grains and pits up to a millimetre.
  if (kind == "foam") {
    return {region_mm, 0.03, 0.8, 1.2, {0.1, 0.3}, {0.05, 0.3}, 0.15, 0.06, 0.5, seed};
  }
  if (kind == "felt") {
    return {region_mm, 0.06, 0.4, 2.0, {0.08, 0.2}, {0.05, 0.15}, 0.5, 0.1, 0.3, seed};
  }
  if (kind == "paper") {
    return {region_mm, 0.01, 0.5, 0.3, {0.1, 0.2}, {0.02, 0.05}, 0.3, 0.03, 0.3, seed};
  }
  if (kind == "stone") {
    return {region_mm, 0.12, 2.0, 0.8, {0.15, 0.5}, {0.1, 0.5}, 0.3, 0.15, 0.8, seed};
  }
  throw std::invalid_argument("unknown ground kind '" + kind +
                              "' (known: foam, felt, paper, stone)");
}

namespace detail {

namespace {

// A cosine cup (or dome): depth at the centre, 0 with zero slope at the radius.
void paint_cup(Canvas& canvas, cv::Point2d center, double radius, double height) {
  const cv::Rect cells =
      canvas.cells_of({center.x - radius, center.y - radius, 2.0 * radius, 2.0 * radius});
  for (int r = cells.y; r < cells.y + cells.height; ++r) {
    float* h = canvas.height.ptr<float>(r);
    for (int c = cells.x; c < cells.x + cells.width; ++c) {
      const cv::Point2d p = canvas.center_of(r, c);
      const double d = std::hypot(p.x - center.x, p.y - center.y);
      if (d < radius) {
        h[c] += static_cast<float>(height * 0.5 * (1.0 + std::cos(std::numbers::pi * d / radius)));
      }
    }
  }
}

void paint_pits(Canvas& canvas, const Ground& ground) {
  const cv::Rect2d& area = ground.region_mm;
  cv::RNG rng(mix_seed(ground.seed, 2));
  const auto count = static_cast<long>(std::lround(ground.pit_density_per_mm2 * area.area()));
  for (long i = 0; i < count; ++i) {
    const cv::Point2d center(rng.uniform(area.x, area.x + area.width),
                             rng.uniform(area.y, area.y + area.height));
    const double radius = rng.uniform(ground.pit_radius_mm[0], ground.pit_radius_mm[1]);
    const double depth = rng.uniform(ground.pit_depth_mm[0], ground.pit_depth_mm[1]);
    const bool bump = rng.uniform(0.0, 1.0) < ground.bump_fraction;
    paint_cup(canvas, center, radius, bump ? depth : -depth);
  }
}

float weave_height(const Weave& weave, double x, double y) {
  const cv::Point2d p = to_local({{weave.region_mm.x + 0.5 * weave.region_mm.width,
                                   weave.region_mm.y + 0.5 * weave.region_mm.height},
                                  weave.rotation_deg},
                                 x, y);
  const double pitch = weave.pitch_mm;
  const double half = 0.5 * weave.thread_mm;
  const double wave = 0.25 * weave.height_mm;  // how far a thread dips under its crossing one
  const double thick = 0.5 * weave.height_mm;  // a thread's half thickness
  const double i = std::round(p.x / pitch);
  const double j = std::round(p.y / pitch);
  const double dx = p.x - i * pitch;
  const double dy = p.y - j * pitch;
  double top = 0.0;
  // Warp along y and weft along x, in opposite phase: each lies over the other
  // at every other crossing.
  if (std::abs(dx) < half) {
    const double centre = wave * (1.0 + std::cos(std::numbers::pi * (p.y / pitch + i)));
    top = std::max(top, centre + thick * std::sqrt(1.0 - (dx / half) * (dx / half)));
  }
  if (std::abs(dy) < half) {
    const double centre = wave * (1.0 - std::cos(std::numbers::pi * (p.x / pitch + j)));
    top = std::max(top, centre + thick * std::sqrt(1.0 - (dy / half) * (dy / half)));
  }
  return static_cast<float>(top);
}

}  // namespace

cv::Mat unit_noise(const Canvas& canvas, const cv::Rect& cells, const cv::Rect2d& region,
                   double wavelength_mm, std::uint64_t seed);

void paint_ground(Canvas& canvas, const Ground& ground) {
  const cv::Rect cells = canvas.cells_of(ground.region_mm);
  if (ground.relief_rms_mm > 0.0) {
    cv::Mat target = canvas.height(cells);
    target += ground.relief_rms_mm *
              unit_noise(canvas, cells, ground.region_mm, ground.relief_wavelength_mm, ground.seed);
  }
  paint_pits(canvas, ground);
  if (ground.albedo_rms > 0.0) {
    cv::Mat texture =
        1.0 + ground.albedo_rms * unit_noise(canvas, cells, ground.region_mm,
                                             ground.albedo_wavelength_mm, mix_seed(ground.seed, 3));
    cv::Mat target = canvas.albedo(cells);
    const cv::Mat clipped = cv::max(texture, 0.0);
    const cv::Mat textured = target.mul(clipped);
    textured.copyTo(target);
  }
}

void paint_weave(Canvas& canvas, const Weave& weave, const Solid& solid) {
  canvas.paint(
      weave.region_mm, [&](double x, double y) { return weave_height(weave, x, y); }, solid.combine,
      solid.albedo);
}

void paint_albedo_noise(Canvas& canvas, const AlbedoNoise& noise) {
  const cv::Rect cells = canvas.cells_of(noise.region_mm);
  const cv::Mat values = noise.mean + noise.rms * unit_noise(canvas, cells, noise.region_mm,
                                                             noise.wavelength_mm, noise.seed);
  const cv::Mat clipped = cv::max(values, 0.0);
  clipped.copyTo(canvas.albedo(cells));
}

}  // namespace detail
}  // namespace horizon::sim
