#include "horizon/sim/lamps.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <stdexcept>

namespace horizon::sim {

namespace {
double radians(double degrees) {
  return degrees * std::numbers::pi / 180.0;
}
}  // namespace

double beam_factor(const Beam& beam, const cv::Vec3d& lamp_mm, const cv::Vec3d& point_mm) {
  const cv::Vec3d axis = beam.aim_mm - lamp_mm;
  const cv::Vec3d ray = point_mm - lamp_mm;
  const double cosine = axis.dot(ray) / std::sqrt(axis.dot(axis) * ray.dot(ray));
  const double off_deg = std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / std::numbers::pi;
  const double inner = 0.5 * (beam.angle_deg - beam.edge_deg);
  const double outer = 0.5 * (beam.angle_deg + beam.edge_deg);
  if (off_deg <= inner) {
    return 1.0;
  }
  if (off_deg >= outer) {
    return 0.0;
  }
  return 0.5 * (1.0 + std::cos(std::numbers::pi * (off_deg - inner) / (outer - inner)));
}

std::vector<SimLamp> standard_lamps(double distance_mm, double elevation_deg) {
  const double horizontal = distance_mm * std::cos(radians(elevation_deg));
  const double up = distance_mm * std::sin(radians(elevation_deg));
  std::vector<SimLamp> lamps;
  for (std::size_t i = 0; i < kStandardNames.size(); ++i) {
    const double azimuth = radians(45.0 * static_cast<double>(i));
    // Rounded to a micrometre, so W is at y = 0, not -0.000...
    const auto micrometres = [](double mm) { return std::round(mm * 1e3) / 1e3 + 0.0; };
    lamps.push_back({kStandardNames[i],
                     {micrometres(horizontal * std::sin(azimuth)),
                      micrometres(horizontal * std::cos(azimuth)), micrometres(up)},
                     1.0,
                     std::nullopt});
  }
  return lamps;
}

std::vector<SimLamp> with_imbalance(std::vector<SimLamp> lamps, double imbalance,
                                    std::uint64_t seed) {
  cv::RNG rng(seed);
  for (SimLamp& lamp : lamps) {
    lamp.intensity *= 1.0 + imbalance * rng.uniform(-1.0, 1.0);
  }
  return lamps;
}

double azimuth_deg_of(const std::string& standard_name) {
  for (std::size_t i = 0; i < kStandardNames.size(); ++i) {
    if (standard_name == kStandardNames[i]) {
      return 45.0 * static_cast<double>(i);
    }
  }
  throw std::invalid_argument("unknown lamp name '" + standard_name + "' (expected N, NE, ... NW)");
}

}  // namespace horizon::sim
