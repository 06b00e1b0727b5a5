#pragma once

// The two standard directions around an azimuth, as relighting interpolates
// the horizon maps between them. The horizon stage corrects its maps through
// the same interpolation, so both take it from here.

#include <cmath>

#include "horizon/pipeline/io/directions.hpp"

namespace horizon::pipeline::detail {

inline constexpr double kStandardStepDeg = 45.0;  // between neighbouring standard azimuths

// A compass bearing in [0, 360).
inline double wrap_azimuth(double azimuth_deg) {
  const double wrapped = std::fmod(azimuth_deg, 360.0);
  return wrapped < 0.0 ? wrapped + 360.0 : wrapped;
}

struct AzimuthBracket {
  int lower;      // index into kStandardDirections
  int upper;      // the next one clockwise
  double weight;  // of `upper`: 0 at `lower`, 1 at `upper`
};

inline AzimuthBracket azimuth_bracket(double azimuth_deg) {
  const double s = wrap_azimuth(azimuth_deg) / kStandardStepDeg;
  const double below = std::floor(s);
  const int n = static_cast<int>(kStandardDirections.size());
  const int lower = static_cast<int>(below) % n;
  return {lower, (lower + 1) % n, s - below};
}

}  // namespace horizon::pipeline::detail
