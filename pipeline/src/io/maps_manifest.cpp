#include "maps_manifest.hpp"

#include <cmath>
#include <set>

#include "horizon/pipeline/io/directions.hpp"
#include "json_fields.hpp"

namespace horizon::pipeline::io_detail {
namespace {

json direction_to_json(const HorizonMap& map) {
  json entry{{"name", map.name}, {"azimuth_deg", map.azimuth_deg}, {"file", horizon_file(map)}};
  merge_unknown_keys(entry, map.extra);
  return entry;
}

// Fills Maps (images aside) from a parsed maps.json, one block at a time.
class MapsParser {
 public:
  MapsParser(const json& document, std::vector<FormatProblem>& problems)
      : root_{&document, ""}, fields_(kMapsManifestFile, problems) {}

  Maps parse();

 private:
  bool parse_format();
  void parse_size();
  void parse_directions();
  std::optional<HorizonMap> parse_direction(const Node& entry);
  void parse_images();
  void parse_provenance();

  Node root_;
  JsonFields fields_;
  Maps maps_;
};

Maps MapsParser::parse() {
  if (!root_.value->is_object()) {
    fields_.problem("", "expected a JSON object, got " + type_name(*root_.value));
    return maps_;
  }
  if (!parse_format())
    return maps_;
  parse_size();
  maps_.homography_px_to_mm =
      fields_.homography(root_, "homography_px_to_mm", Need::Required).value_or(cv::Matx33d::eye());
  parse_directions();
  parse_images();
  parse_provenance();
  maps_.extra = unknown_keys(*root_.value, maps_to_json(maps_));
  return maps_;
}

bool MapsParser::parse_format() {
  auto format = fields_.string(root_, "format", Need::Required);
  if (!format)
    return false;
  if (*format == kMapsFormat)
    return true;
  if (format->starts_with("horizon-maps/"))
    fields_.problem("format",
                    "unsupported version \"" + *format + "\"; this reader knows " + kMapsFormat);
  else
    fields_.problem("format",
                    "\"" + *format + "\" is not a maps manifest (expected " + kMapsFormat + ")");
  return false;
}

void MapsParser::parse_size() {
  for (const auto& [key, target] :
       {std::pair{"width", &maps_.width}, std::pair{"height", &maps_.height}}) {
    auto value = fields_.integer(root_, key, Need::Required);
    if (value && *value <= 0)
      fields_.problem(key, "must be at least 1, got " + std::to_string(*value));
    else if (value)
      *target = *value;
  }
}

void MapsParser::parse_directions() {
  auto directions = fields_.array(root_, "directions", Need::Required);
  if (!directions)
    return;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < directions->value->size(); ++i) {
    const Node entry{&(*directions->value)[i], element_path(directions->path, i)};
    auto map = parse_direction(entry);
    if (map && !seen.insert(map->name).second)
      fields_.problem(entry.path, "direction " + map->name + " is listed twice");
    else if (map)
      maps_.directions.push_back(std::move(*map));
  }
}

std::optional<HorizonMap> MapsParser::parse_direction(const Node& entry) {
  if (!entry.value->is_object()) {
    fields_.problem(entry.path, "expected an object, got " + type_name(*entry.value));
    return std::nullopt;
  }
  auto name = fields_.string(entry, "name", Need::Required);
  auto azimuth = fields_.number(entry, "azimuth_deg", Need::Required);
  auto file = fields_.folder_path(entry, "file", Need::Required);
  const auto standard = name ? compass_azimuth_deg(*name) : std::nullopt;
  if (name && !standard)
    fields_.problem(entry.path + ".name",
                    "\"" + *name + "\" is not a point of the 32-point compass (" +
                        standard_direction_names() + ", NNE, ENE, ..., NbE, NEbN, ...)");
  if (standard && azimuth && std::abs(*standard - *azimuth) > 1e-9)
    fields_.problem(entry.path + ".azimuth_deg", "direction " + *name + " has azimuth " +
                                                     json(*standard).dump() + ", not " +
                                                     json(*azimuth).dump());
  if (!standard || !azimuth || !file)
    return std::nullopt;
  HorizonMap map{*name, *azimuth, cv::Mat(), *file, json::object()};
  map.extra = unknown_keys(*entry.value, direction_to_json(map));
  return map;
}

void MapsParser::parse_images() {
  if (auto normals = fields_.object(root_, "normals", Need::Required))
    maps_.normals_file = fields_.folder_path(*normals, "file", Need::Required).value_or("");
  if (auto albedo = fields_.object(root_, "albedo", Need::Required)) {
    maps_.albedo_file = fields_.folder_path(*albedo, "file", Need::Required).value_or("");
    maps_.albedo_scale = fields_.positive(*albedo, "albedo_scale", Need::Required).value_or(1.0);
  }
}

void MapsParser::parse_provenance() {
  if (auto session = fields_.object(root_, "session", Need::Required)) {
    maps_.session_id = fields_.string(*session, "id", Need::Required).value_or("");
    maps_.session_sha256 = fields_.sha256(*session, "sha256", Need::Required).value_or("");
  }
  if (auto pipeline = fields_.object(root_, "pipeline", Need::Required)) {
    maps_.pipeline_version = fields_.string(*pipeline, "version", Need::Required).value_or("");
    if (auto parameters = fields_.object(*pipeline, "parameters", Need::Required))
      maps_.pipeline_parameters = *parameters->value;
  }
}

}  // namespace

std::string horizon_file(const HorizonMap& map) {
  return map.file.empty() ? "horizon/" + map.name + ".png" : map.file;
}

Maps maps_from_text(const std::string& json_text, std::vector<FormatProblem>& problems) {
  auto document = parse_json_text(json_text, kMapsManifestFile, problems);
  if (!document)
    return {};
  return MapsParser(*document, problems).parse();
}

json maps_to_json(const Maps& maps) {
  json directions = json::array();
  for (const auto& map : maps.directions)
    directions.push_back(direction_to_json(map));
  json document{
      {"format", kMapsFormat},
      {"width", maps.width},
      {"height", maps.height},
      {"homography_px_to_mm", homography_to_json(maps.homography_px_to_mm)},
      {"directions", directions},
      {"normals", {{"file", maps.normals_file}}},
      {"albedo", {{"file", maps.albedo_file}, {"albedo_scale", maps.albedo_scale}}},
      {"session", {{"id", maps.session_id}, {"sha256", maps.session_sha256}}},
      {"pipeline", {{"version", maps.pipeline_version}, {"parameters", maps.pipeline_parameters}}}};
  merge_unknown_keys(document, maps.extra);
  return document;
}

}  // namespace horizon::pipeline::io_detail
