#include "session_manifest.hpp"

#include <regex>
#include <set>

#include "horizon/pipeline/io/directions.hpp"
#include "json_fields.hpp"

namespace horizon::pipeline::io_detail {
namespace {

const std::set<std::string> kStates{"capturing", "interrupted", "complete", "failed"};

// Checked as a double first so that a huge integer cannot wrap around into range.
bool is_corner_count(const json& value) {
  return value.is_number_integer() && value.get<double>() >= 2 && value.get<double>() <= 10000;
}

// Fills a SessionManifest from a parsed session.json, one block at a time.
class ManifestParser {
 public:
  ManifestParser(const json& document, std::vector<FormatProblem>& problems)
      : root_{&document, ""}, fields_(kSessionManifestFile, problems) {}

  SessionManifest parse();

 private:
  bool parse_format();
  void parse_header();
  void parse_lamps();
  std::optional<SessionLamp> parse_lamp(const Node& entry);
  void check_lamp_set();
  void parse_camera();
  void parse_response(const Node& camera);
  void parse_geometry();
  void parse_checkerboard(const Node& geometry);
  void parse_images();
  void parse_lamp_images(const Node& images, const std::string& key,
                         std::map<std::string, ImageRef>& refs, bool may_be_incomplete);
  std::optional<ImageRef> parse_image_ref(const Node& parent, const std::string& key, Need need);
  void check_image_coverage(const Node& block, const std::string& key, bool may_be_incomplete);

  Node root_;
  JsonFields fields_;
  SessionManifest manifest_;
};

SessionManifest ManifestParser::parse() {
  if (!root_.value->is_object()) {
    fields_.problem("", "expected a JSON object, got " + type_name(*root_.value));
    return manifest_;
  }
  // Later checks would only be noise on a file of another kind or version.
  if (!parse_format())
    return manifest_;
  parse_header();
  parse_lamps();
  parse_camera();
  parse_geometry();
  parse_images();
  manifest_.extra = unknown_keys(*root_.value, session_manifest_to_json(manifest_));
  return manifest_;
}

bool ManifestParser::parse_format() {
  auto format = fields_.string(root_, "format", Need::Required);
  if (!format)
    return false;
  if (*format == kSessionFormat)
    return true;
  if (format->starts_with("horizon-session/"))
    fields_.problem("format",
                    "unsupported version \"" + *format + "\"; this reader knows " + kSessionFormat);
  else
    fields_.problem("format", "\"" + *format + "\" is not a session manifest (expected " +
                                  kSessionFormat + ")");
  return false;
}

void ManifestParser::parse_header() {
  auto id = fields_.string(root_, "id", Need::Required);
  if (id && id->empty())
    fields_.problem("id", "must not be empty");
  manifest_.id = id.value_or("");
  manifest_.created = fields_.string(root_, "created", Need::Required).value_or("");
  // libstdc++'s regex matches by recursion, a few frames per character: an
  // unbounded `\d+` let a fraction of 100,000 digits overflow the stack.
  // Nine digits are nanoseconds.
  static const std::regex kIsoUtc(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d{1,9})?Z)");
  if (!manifest_.created.empty() && !std::regex_match(manifest_.created, kIsoUtc))
    fields_.problem("created",
                    "expected an ISO 8601 UTC time such as 2026-12-14T10:31:07Z, got \"" +
                        manifest_.created + "\"");
  if (auto state = fields_.string(root_, "state", Need::Required)) {
    manifest_.state = *state;
    if (!kStates.contains(*state))
      fields_.problem("state", "unknown state \"" + *state +
                                   "\" (expected capturing, interrupted, complete or failed)");
  }
}

void ManifestParser::parse_lamps() {
  auto lamps = fields_.array(root_, "lamps", Need::Required);
  if (!lamps)
    return;
  for (std::size_t i = 0; i < lamps->value->size(); ++i) {
    const Node entry{&(*lamps->value)[i], element_path(lamps->path, i)};
    if (auto lamp = parse_lamp(entry))
      manifest_.lamps.push_back(*lamp);
  }
  check_lamp_set();
}

std::optional<SessionLamp> ManifestParser::parse_lamp(const Node& entry) {
  if (!entry.value->is_object()) {
    fields_.problem(entry.path, "expected an object, got " + type_name(*entry.value));
    return std::nullopt;
  }
  auto name = fields_.string(entry, "name", Need::Required);
  auto position = fields_.vec3(entry, "position_mm", Need::Required);
  if (name && !standard_azimuth_deg(*name)) {
    fields_.problem(entry.path + ".name", "\"" + *name + "\" is not a standard lamp name (" +
                                              standard_direction_names() + ")");
    return std::nullopt;
  }
  if (position && !((*position)[2] > 0))
    fields_.problem(entry.path + ".position_mm", "the lamp is not above the target plane (z = " +
                                                     json((*position)[2]).dump() + ")");
  if (!name || !position)
    return std::nullopt;
  SessionLamp lamp{*name, *position, json::object()};
  lamp.extra = unknown_keys(*entry.value, {{"name", 0}, {"position_mm", 0}});
  return lamp;
}

void ManifestParser::check_lamp_set() {
  std::set<std::string> seen;
  for (const auto& lamp : manifest_.lamps) {
    if (!seen.insert(lamp.name).second)
      fields_.problem("lamps", "lamp " + lamp.name + " is listed twice");
  }
  std::string missing;
  for (const auto& direction : kStandardDirections) {
    if (!seen.contains(direction.name))
      missing += std::string(missing.empty() ? "" : " ") + direction.name;
  }
  if (!missing.empty())
    fields_.problem("lamps", "missing lamp(s) " + missing + "; all eight (" +
                                 standard_direction_names() + ") are required");
}

void ManifestParser::parse_camera() {
  auto camera = fields_.object(root_, "camera", Need::Required);
  if (!camera)
    return;
  parse_response(*camera);
  if (auto black = fields_.number(*camera, "black_level", Need::Required)) {
    manifest_.camera.black_level = *black;
    if (!(*black >= 0 && *black < 1))
      fields_.problem("camera.black_level",
                      "must be a fraction of full scale in [0, 1), got " + json(*black).dump());
  }
  manifest_.camera.exposure_us =
      fields_.positive(*camera, "exposure_us", Need::Required).value_or(0);
  manifest_.camera.gain = fields_.positive(*camera, "gain", Need::Required).value_or(0);
}

void ManifestParser::parse_response(const Node& camera) {
  auto response = fields_.member(camera, "response", Need::Required);
  if (!response)
    return;
  const json& value = *response->value;
  if (value == "linear") {
    manifest_.camera.response = {Response::Linear, 1.0};
  } else if (value == "srgb") {
    manifest_.camera.response = {Response::Srgb, 1.0};
  } else if (value.is_object()) {
    if (auto gamma = fields_.positive(*response, "gamma", Need::Required))
      manifest_.camera.response = {Response::Gamma, *gamma};
  } else {
    fields_.problem(response->path,
                    "expected \"linear\", \"srgb\" or {\"gamma\": number}, got " + value.dump());
  }
}

void ManifestParser::parse_geometry() {
  auto geometry = fields_.object(root_, "geometry", Need::Required);
  if (!geometry)
    return;
  parse_checkerboard(*geometry);
  manifest_.geometry.homography_px_to_mm =
      fields_.homography(*geometry, "homography_px_to_mm", Need::Optional);
  const bool has_checkerboard = geometry->value->contains("checkerboard");
  if (!has_checkerboard && !geometry->value->contains("homography_px_to_mm"))
    fields_.problem("geometry", "needs a \"checkerboard\" block or a \"homography_px_to_mm\"");
}

void ManifestParser::parse_checkerboard(const Node& geometry) {
  auto board = fields_.object(geometry, "checkerboard", Need::Optional);
  if (!board)
    return;
  CheckerboardGeometry checkerboard;
  checkerboard.image = fields_.folder_path(*board, "image", Need::Required).value_or("");
  checkerboard.sha256 = fields_.sha256(*board, "sha256", Need::Required).value_or("");
  checkerboard.square_mm = fields_.positive(*board, "square_mm", Need::Required).value_or(0);
  if (auto corners = fields_.array(*board, "inner_corners", Need::Required)) {
    const json& value = *corners->value;
    if (value.size() == 2 && is_corner_count(value[0]) && is_corner_count(value[1])) {
      checkerboard.inner_cols = value[0].get<int>();
      checkerboard.inner_rows = value[1].get<int>();
    } else {
      fields_.problem(corners->path,
                      "expected [cols, rows], two integers from 2 to 10000, got " + value.dump());
    }
  }
  manifest_.geometry.checkerboard = checkerboard;
}

std::optional<ImageRef> ManifestParser::parse_image_ref(const Node& parent, const std::string& key,
                                                        Need need) {
  auto entry = fields_.object(parent, key, need);
  if (!entry)
    return std::nullopt;
  auto file = fields_.folder_path(*entry, "file", Need::Required);
  auto sha256 = fields_.sha256(*entry, "sha256", Need::Required);
  if (!file || !sha256)
    return std::nullopt;
  return ImageRef{*file, *sha256};
}

void ManifestParser::parse_images() {
  auto images = fields_.object(root_, "images", Need::Required);
  if (!images)
    return;
  parse_lamp_images(*images, "white", manifest_.white, false);
  parse_lamp_images(*images, "target", manifest_.target, manifest_.state != "complete");
  manifest_.dark = parse_image_ref(*images, "dark", Need::Optional);
}

void ManifestParser::parse_lamp_images(const Node& images, const std::string& key,
                                       std::map<std::string, ImageRef>& refs,
                                       bool may_be_incomplete) {
  auto block = fields_.object(images, key, Need::Required);
  if (!block)
    return;
  check_image_coverage(*block, key, may_be_incomplete);
  for (const auto& [lamp, entry] : block->value->items()) {
    if (!standard_azimuth_deg(lamp)) {
      fields_.problem(member_path(block->path, lamp), "image for an unknown lamp \"" + lamp +
                                                          "\" (lamps are " +
                                                          standard_direction_names() + ")");
      continue;
    }
    if (auto ref = parse_image_ref(*block, lamp, Need::Required))
      refs[lamp] = *ref;
  }
}

void ManifestParser::check_image_coverage(const Node& block, const std::string& key,
                                          bool may_be_incomplete) {
  using Kind = FormatProblem::Kind;
  for (const auto& direction : kStandardDirections) {
    if (block.value->contains(direction.name))
      continue;
    const std::string why =
        may_be_incomplete ? " (not captured yet: the session is " + manifest_.state + ")" : "";
    fields_.problem("images." + key, std::string("no image for lamp ") + direction.name + why,
                    may_be_incomplete ? Kind::Incomplete : Kind::Malformed);
  }
}

}  // namespace

SessionManifest manifest_from_text(const std::string& json_text,
                                   std::vector<FormatProblem>& problems) {
  auto document = parse_json_text(json_text, kSessionManifestFile, problems);
  if (!document)
    return {};
  return ManifestParser(*document, problems).parse();
}

bool has_blocking_problem(const std::vector<FormatProblem>& problems, bool allow_incomplete) {
  for (const auto& problem : problems) {
    if (!allow_incomplete || problem.kind != FormatProblem::Kind::Incomplete)
      return true;
  }
  return false;
}

}  // namespace horizon::pipeline::io_detail
