#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace horizon::sim {

// The standard lamp names in compass order; azimuth = index * 45 degrees.
inline constexpr std::array<const char*, 8> kStandardNames{"N", "NE", "E", "SE",
                                                           "S", "SW", "W", "NW"};

// A positional lamp. Irradiance at distance d and incidence i is
// intensity * cos(i) * (kReferenceDistanceMm / d)^2, so a lamp of intensity 1
// gives irradiance 1 on a surface facing it from 700 mm.
struct SimLamp {
  std::string name;
  cv::Vec3d position_mm;
  double intensity = 1.0;
};

inline constexpr double kReferenceDistanceMm = 700.0;

// Eight lamps at the compass azimuths (DESIGN.md: N at (0, 495, 495)).
std::vector<SimLamp> standard_lamps(double distance_mm = 700.0, double elevation_deg = 45.0);

// Bulbs are never matched: each intensity is multiplied by 1 + imbalance * u,
// u uniform in [-1, 1] from the seed, so the same rig always has the same bulbs.
std::vector<SimLamp> with_imbalance(std::vector<SimLamp> lamps, double imbalance,
                                    std::uint64_t seed);

double azimuth_deg_of(const std::string& standard_name);  // throws on an unknown name

}  // namespace horizon::sim
