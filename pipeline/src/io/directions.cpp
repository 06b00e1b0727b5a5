#include "horizon/pipeline/io/directions.hpp"

namespace horizon::pipeline {

std::optional<double> standard_azimuth_deg(std::string_view name) {
  for (const auto& direction : kStandardDirections) {
    if (name == direction.name)
      return direction.azimuth_deg;
  }
  return std::nullopt;
}

const char* standard_direction_names() {
  return "N NE E SE S SW W NW";
}

}  // namespace horizon::pipeline
