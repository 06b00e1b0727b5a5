#pragma once

// The eight standard directions (DESIGN.md "Conventions"): lamps carry these
// names and horizon maps exist for each of them; maps may hold more
// directions between them, named by the 32-point compass.

#include <array>
#include <optional>
#include <string_view>
#include <vector>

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

// The 32 points of the mariner's compass, 11.25 degrees apart: the names a
// horizon map may carry (maps.json `directions`). Every 4th is a standard
// direction, every 2nd one of the 16 (N, NNE, NE, ENE, ...).
inline constexpr std::array<StandardDirection, 32> kCompassPoints{
    {{"N", 0.0},      {"NbE", 11.25},   {"NNE", 22.5},    {"NEbN", 33.75},  {"NE", 45.0},
     {"NEbE", 56.25}, {"ENE", 67.5},    {"EbN", 78.75},   {"E", 90.0},      {"EbS", 101.25},
     {"ESE", 112.5},  {"SEbE", 123.75}, {"SE", 135.0},    {"SEbS", 146.25}, {"SSE", 157.5},
     {"SbE", 168.75}, {"S", 180.0},     {"SbW", 191.25},  {"SSW", 202.5},   {"SWbS", 213.75},
     {"SW", 225.0},   {"SWbW", 236.25}, {"WSW", 247.5},   {"WbS", 258.75},  {"W", 270.0},
     {"WbN", 281.25}, {"WNW", 292.5},   {"NWbW", 303.75}, {"NW", 315.0},    {"NWbN", 326.25},
     {"NNW", 337.5},  {"NbW", 348.75}}};

// The azimuth of a standard direction, or nothing when `name` is not one.
std::optional<double> standard_azimuth_deg(std::string_view name);

// The azimuth of a compass point (kCompassPoints), or nothing.
std::optional<double> compass_azimuth_deg(std::string_view name);

// The `count` compass points evenly around from N (8, 16 or 32). Throws
// std::invalid_argument for another count.
std::vector<StandardDirection> compass_points(int count);

// "N NE E SE S SW W NW", for messages.
const char* standard_direction_names();

}  // namespace horizon::pipeline
