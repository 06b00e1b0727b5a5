#include "horizon/pipeline/io/compass_pick.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include "horizon/pipeline/io/directions.hpp"

namespace horizon::pipeline {
namespace {

double degrees(double radians) {
  return radians * 180.0 / CV_PI;
}

struct Candidate {
  std::size_t direction;  // index into kStandardDirections
  std::size_t light;
  double off_deg;
  LightAngles angles;

  // Rounding the azimuth difference lets two lights a fraction of a degree
  // apart (two rings of a dome at one azimuth) be told apart by elevation.
  auto rank() const {
    return std::make_tuple(std::lround(off_deg), std::abs(angles.elevation_deg - 45.0), light,
                           direction);
  }
};

}  // namespace

LightAngles light_angles(const cv::Vec3d& v) {
  double azimuth = degrees(std::atan2(v[0], v[1]));
  if (azimuth < 0)
    azimuth += 360.0;
  if (azimuth >= 360.0)
    azimuth -= 360.0;
  return {azimuth, degrees(std::atan2(v[2], std::hypot(v[0], v[1])))};
}

double azimuth_difference_deg(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

std::vector<CompassPick> pick_compass(const std::vector<cv::Vec3d>& lights) {
  if (lights.size() < kStandardDirections.size())
    throw std::invalid_argument("--pick compass needs at least 8 lights, the light file has " +
                                std::to_string(lights.size()));
  std::vector<Candidate> candidates;
  for (std::size_t d = 0; d < kStandardDirections.size(); ++d) {
    for (std::size_t l = 0; l < lights.size(); ++l) {
      const LightAngles angles = light_angles(lights[l]);
      candidates.push_back(
          {d, l, azimuth_difference_deg(angles.azimuth_deg, kStandardDirections[d].azimuth_deg),
           angles});
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.rank() < b.rank(); });
  std::vector<bool> direction_done(kStandardDirections.size(), false);
  std::vector<bool> light_used(lights.size(), false);
  std::vector<CompassPick> picks(kStandardDirections.size());
  for (const Candidate& candidate : candidates) {
    if (direction_done[candidate.direction] || light_used[candidate.light])
      continue;
    direction_done[candidate.direction] = true;
    light_used[candidate.light] = true;
    const StandardDirection& direction = kStandardDirections[candidate.direction];
    picks[candidate.direction] = {direction.name, direction.azimuth_deg, candidate.light,
                                  candidate.angles, candidate.off_deg};
  }
  return picks;
}

}  // namespace horizon::pipeline
