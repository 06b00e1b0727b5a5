#include "horizon/pipeline/io/directions.hpp"

#include <stdexcept>
#include <string>

namespace horizon::pipeline {

std::optional<double> standard_azimuth_deg(std::string_view name) {
  for (const auto& direction : kStandardDirections) {
    if (name == direction.name)
      return direction.azimuth_deg;
  }
  return std::nullopt;
}

std::optional<double> compass_azimuth_deg(std::string_view name) {
  for (const auto& point : kCompassPoints) {
    if (name == point.name)
      return point.azimuth_deg;
  }
  return std::nullopt;
}

std::vector<StandardDirection> compass_points(int count) {
  if (count != 8 && count != 16 && count != 32)
    throw std::invalid_argument("horizon maps come in 8, 16 or 32 directions, not " +
                                std::to_string(count));
  std::vector<StandardDirection> points;
  const int step = static_cast<int>(kCompassPoints.size()) / count;
  for (int k = 0; k < count; ++k)
    points.push_back(kCompassPoints[static_cast<std::size_t>(k * step)]);
  return points;
}

const char* standard_direction_names() {
  return "N NE E SE S SW W NW";
}

}  // namespace horizon::pipeline
