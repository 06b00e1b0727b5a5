#include "horizon/sim/lamps.hpp"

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
                     1.0});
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
