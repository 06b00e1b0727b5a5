#pragma once

// The eight standard directions (DESIGN.md "Conventions"): lamps carry these
// names and horizon maps exist for each of them.

#include <array>
#include <optional>
#include <string_view>

namespace horizon::pipeline {

struct StandardDirection {
  const char* name;
  double azimuth_deg;  // compass bearing seen from the camera: N = 0, E = 90
};

inline constexpr std::array<StandardDirection, 8> kStandardDirections{{{"N", 0.0},
                                                                       {"NE", 45.0},
                                                                       {"E", 90.0},
                                                                       {"SE", 135.0},
                                                                       {"S", 180.0},
                                                                       {"SW", 225.0},
                                                                       {"W", 270.0},
                                                                       {"NW", 315.0}}};

// The azimuth of a standard direction, or nothing when `name` is not one.
std::optional<double> standard_azimuth_deg(std::string_view name);

// "N NE E SE S SW W NW", for messages.
const char* standard_direction_names();

}  // namespace horizon::pipeline
