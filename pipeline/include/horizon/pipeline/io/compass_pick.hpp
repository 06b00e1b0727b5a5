#pragma once

// Choosing, from a dome's many lights, the eight nearest the compass
// directions of the standard rig (`horizon import --pick compass`).

#include <cstddef>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace horizon::pipeline {

// Compass azimuth (N = 0, E = 90, clockwise seen from the camera, in
// [0, 360)) and elevation above the target plane, both in degrees, of a
// direction or a position seen from the target centre.
struct LightAngles {
  double azimuth_deg;
  double elevation_deg;
};
LightAngles light_angles(const cv::Vec3d& direction_or_position);

// The smallest angle between two azimuths, in [0, 180].
double azimuth_difference_deg(double a, double b);

struct CompassPick {
  std::string direction;  // N, NE, ... NW
  double direction_azimuth_deg;
  std::size_t light;  // index into the lights given
  LightAngles angles;
  double off_deg;  // azimuth difference from the direction's
};

// One light per standard direction, each light used at most once, in the
// standard order N NE E SE S SW W NW. The pairs (direction, light) are taken
// greedily, best first: smallest azimuth difference rounded to whole degrees,
// then elevation nearest 45 degrees (the standard rig's), then the earlier
// light. Throws std::invalid_argument with fewer than eight lights.
std::vector<CompassPick> pick_compass(const std::vector<cv::Vec3d>& lights);

// A pick this far or more from its direction's azimuth is worth a warning: it
// is nearer the neighbouring direction's 45-degree sector edge than its own.
inline constexpr double kCompassWarnDeg = 15.0;

}  // namespace horizon::pipeline
