#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace horizon::sim {

// The standard lamp names in compass order; azimuth = index * 45 degrees.
inline constexpr std::array<const char*, 8> kStandardNames{"N", "NE", "E", "SE",
                                                           "S", "SW", "W", "NW"};

// A positional lamp. Irradiance at distance d and incidence i is
// intensity * cos(i) * (kReferenceDistanceMm / d)^2, so a lamp of intensity 1
// gives irradiance 1 on a surface facing it from 700 mm.
// A reflector lamp's cone (an MR16 halogen's): full intensity on its axis out
// to (angle - edge) / 2 off it, a raised-cosine fall to 0 at (angle + edge) / 2,
// so that `angle_deg` is the full width at half maximum, as datasheets give it.
struct Beam {
  double angle_deg = 36.0;
  double edge_deg = 12.0;
  cv::Vec3d aim_mm{0.0, 0.0, 0.0};  // the point the axis goes through
};

// The beam's relative intensity toward a point, 0..1.
double beam_factor(const Beam& beam, const cv::Vec3d& lamp_mm, const cv::Vec3d& point_mm);

// A positional lamp; with a beam, the irradiance is also multiplied by the
// beam's factor toward the point (none: a bare bulb, the same in every direction).
struct SimLamp {
  std::string name;
  cv::Vec3d position_mm;
  double intensity = 1.0;
  std::optional<Beam> beam = std::nullopt;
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
