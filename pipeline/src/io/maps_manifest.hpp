#pragma once

#include <string>
#include <vector>

#include "horizon/pipeline/io/maps.hpp"

namespace horizon::pipeline::io_detail {

// Parses maps.json text (no images), recording every problem against
// "maps.json"; what could be read is returned either way.
Maps maps_from_text(const std::string& json_text, std::vector<FormatProblem>& problems);

nlohmann::json maps_to_json(const Maps& maps);

// Where a horizon map's image lives: its own `file`, or horizon/<name>.png.
std::string horizon_file(const HorizonMap& map);

}  // namespace horizon::pipeline::io_detail
