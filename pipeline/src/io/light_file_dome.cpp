// relight's .dome JSON. The keys read are those relight's Dome::toJson
// writes: "lightConfiguration" ("directional", "spherical" or "lights3d";
// absent means directional, as in relight), "directions", "positionsSphere"
// and "positions3d" (arrays of {"x", "y", "z"}), and "domeDiameter" (mm).
// Everything else (label, notes, imageWidth, ledAdjust...) is ignored.

#include <fstream>
#include <sstream>

#include "horizon/pipeline/io/light_file.hpp"
#include "json_fields.hpp"
#include "light_checks.hpp"

namespace horizon::pipeline {
namespace {

using io_detail::json;

struct Configuration {
  const char* name;
  const char* key;
  LightKind kind;
};

// relight's three configurations and the array each one's lights are in.
constexpr Configuration kConfigurations[] = {
    {"directional", "directions", LightKind::Directions},
    {"spherical", "positionsSphere", LightKind::PositionsMm},
    {"lights3d", "positions3d", LightKind::PositionsMm},
};

const Configuration& configuration_of(const json& dome, const std::string& label) {
  if (!dome.contains("lightConfiguration"))
    return kConfigurations[0];
  const json& value = dome["lightConfiguration"];
  for (const auto& configuration : kConfigurations) {
    if (value == configuration.name)
      return configuration;
  }
  throw ImportError(label +
                    ": lightConfiguration: expected \"directional\", \"spherical\" or "
                    "\"lights3d\", got " +
                    value.dump());
}

cv::Vec3d light_vector(const json& entry, const std::string& where) {
  if (!entry.is_object())
    throw ImportError(where + ": expected an object {\"x\", \"y\", \"z\"}, got " + entry.dump());
  cv::Vec3d value;
  for (int k = 0; k < 3; ++k) {
    const std::string axis(1, "xyz"[k]);
    if (!entry.contains(axis) || !entry[axis].is_number())
      throw ImportError(where + "." + axis + ": expected a number, got " +
                        (entry.contains(axis) ? entry[axis].dump() : std::string("nothing")));
    value[k] = entry[axis].get<double>();
  }
  return value;
}

}  // namespace

LightFile parse_dome(const std::string& text, const std::string& label) {
  std::vector<FormatProblem> problems;
  const auto document = io_detail::parse_json_text(text, label, problems);
  if (!document)
    throw ImportError(problems.empty() ? label + ": not JSON"
                                       : problems.front().file + ": " + problems.front().message);
  if (!document->is_object())
    throw ImportError(label + ": expected a JSON object (a relight .dome file)");
  const Configuration& configuration = configuration_of(*document, label);
  const std::string key = configuration.key;
  if (!document->contains(key) || !(*document)[key].is_array() || (*document)[key].empty())
    throw ImportError(label + ": " + key + ": lightConfiguration \"" + configuration.name +
                      "\" needs a non-empty array \"" + key + "\"");
  LightFile file;
  file.format = "dome";
  file.kind = configuration.kind;
  const json& lights = (*document)[key];
  for (std::size_t i = 0; i < lights.size(); ++i) {
    const std::string where = label + ": " + key + "[" + std::to_string(i) + "]";
    const cv::Vec3d value = light_vector(lights[i], where);
    file.lights.push_back({"",
                           configuration.kind == LightKind::Directions
                               ? io_detail::checked_direction(value, where)
                               : io_detail::checked_position(value, where),
                           where});
  }
  if (document->contains("domeDiameter") && (*document)["domeDiameter"].is_number() &&
      (*document)["domeDiameter"].get<double>() > 0)
    file.dome_diameter_mm = (*document)["domeDiameter"].get<double>();
  return file;
}

LightFile read_light_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in.is_open())
    throw ImportError(file.string() + ": cannot be opened");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string label = file.filename().string();
  if (file.extension() == ".dome")
    return parse_dome(text.str(), label);
  return parse_lp(text.str(), label);
}

}  // namespace horizon::pipeline
