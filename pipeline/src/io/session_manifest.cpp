#include "session_manifest.hpp"

#include <algorithm>
#include <cctype>
#include <regex>
#include <set>

#include "horizon/pipeline/io/directions.hpp"
#include "json_fields.hpp"

namespace horizon::pipeline::io_detail {
namespace {

const std::set<std::string> kStates{"capturing", "interrupted", "complete", "failed"};

// A version-2 lamp name becomes part of file names (target/<name>.png), so it
// is kept to characters every file system and shell takes as they are.
bool is_lamp_name(const std::string& name) {
  if (name.empty() || name.size() > 64 || name.front() == '.' || name.front() == '-')
    return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
  });
}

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
  void check_lamp_set(std::size_t listed);
  void parse_camera();
  void parse_response(const Node& camera);
  void parse_geometry();
  void parse_checkerboard(const Node& geometry);
  void parse_white_reference();
  void parse_images();
  void parse_white_images(const Node& images);
  bool is_lamp_key(const std::string& name) const;
  std::vector<std::string> expected_lamps() const;
  void parse_lamp_images(const Node& images, const std::string& key,
                         std::map<std::string, ImageRef>& refs, bool may_be_incomplete);
  std::optional<ImageRef> parse_image_ref(const Node& parent, const std::string& key, Need need);
  void check_image_coverage(const Node& block, const std::string& key, bool may_be_incomplete);

  Node root_;
  JsonFields fields_;
  SessionManifest manifest_;
  bool v2_ = false;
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
  if (v2_)
    parse_white_reference();
  parse_images();
  manifest_.extra = unknown_keys(*root_.value, session_manifest_to_json(manifest_));
  return manifest_;
}

bool ManifestParser::parse_format() {
  auto format = fields_.string(root_, "format", Need::Required);
  if (!format)
    return false;
  if (is_known_session_format(*format)) {
    manifest_.format = *format;
    v2_ = *format == kSessionFormatV2;
    return true;
  }
  const std::string known = std::string(kSessionFormat) + " and " + kSessionFormatV2;
  if (format->starts_with("horizon-session/"))
    fields_.problem("format",
                    "unsupported version \"" + *format + "\"; this reader knows " + known);
  else
    fields_.problem("format", "\"" + *format + "\" is not a session manifest (expected " +
                                  kSessionFormat + " or " + kSessionFormatV2 + ")");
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
  check_lamp_set(lamps->value->size());
}

std::optional<SessionLamp> ManifestParser::parse_lamp(const Node& entry) {
  if (!entry.value->is_object()) {
    fields_.problem(entry.path, "expected an object, got " + type_name(*entry.value));
    return std::nullopt;
  }
  auto name = fields_.string(entry, "name", Need::Required);
  auto position = fields_.vec3(entry, "position_mm", Need::Required);
  if (name && v2_ && !is_lamp_name(*name)) {
    fields_.problem(entry.path + ".name", "\"" + *name +
                                              "\" is not a lamp name (1 to 64 letters, digits, "
                                              "'-', '_' or '.', not starting with '-' or '.')");
    return std::nullopt;
  }
  if (name && !v2_ && !standard_azimuth_deg(*name)) {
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

void ManifestParser::check_lamp_set(std::size_t listed) {
  std::set<std::string> seen;
  for (const auto& lamp : manifest_.lamps) {
    if (!seen.insert(lamp.name).second)
      fields_.problem("lamps", "lamp " + lamp.name + " is listed twice");
  }
  if (v2_) {
    // Fewer than three lights cannot fix a normal; any other set is allowed.
    if (listed < 3)
      fields_.problem("lamps", "needs at least 3 lamps, got " + std::to_string(listed));
    return;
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
  // An imported capture (version 2) may not know its exposure or gain.
  const Need settings = v2_ ? Need::Optional : Need::Required;
  manifest_.camera.exposure_us = fields_.positive(*camera, "exposure_us", settings).value_or(0);
  manifest_.camera.gain = fields_.positive(*camera, "gain", settings).value_or(0);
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

void ManifestParser::parse_white_reference() {
  auto white = fields_.string(root_, "white_reference", Need::Required);
  if (!white)
    return;
  if (*white == "images")
    manifest_.white_reference = WhiteReference::Images;
  else if (*white == "none")
    manifest_.white_reference = WhiteReference::None;
  else
    fields_.problem("white_reference", "expected \"images\" or \"none\", got \"" + *white + "\"");
}

void ManifestParser::parse_white_images(const Node& images) {
  if (manifest_.white_reference == WhiteReference::Images) {
    parse_lamp_images(images, "white", manifest_.white, false);
    return;
  }
  // Images the manifest says do not exist would be ignored by some readers
  // and used by others: refuse the contradiction.
  if (images.value->contains("white"))
    fields_.problem("images.white",
                    "white_reference is \"none\", so there must be no white images");
}

bool ManifestParser::is_lamp_key(const std::string& name) const {
  if (!v2_)
    return standard_azimuth_deg(name).has_value();
  return std::any_of(manifest_.lamps.begin(), manifest_.lamps.end(),
                     [&](const SessionLamp& lamp) { return lamp.name == name; });
}

// The lamps every image block must cover: the eight standard ones in version
// 1 (in their standard order), the manifest's own lamps in version 2.
std::vector<std::string> ManifestParser::expected_lamps() const {
  std::vector<std::string> names;
  if (v2_) {
    for (const auto& lamp : manifest_.lamps)
      names.push_back(lamp.name);
  } else {
    for (const auto& direction : kStandardDirections)
      names.emplace_back(direction.name);
  }
  return names;
}

void ManifestParser::parse_images() {
  auto images = fields_.object(root_, "images", Need::Required);
  if (!images)
    return;
  parse_white_images(*images);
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
    if (!is_lamp_key(lamp)) {
      const std::string known =
          v2_ ? "it is not in lamps" : std::string("lamps are ") + standard_direction_names();
      fields_.problem(member_path(block->path, lamp),
                      "image for an unknown lamp \"" + lamp + "\" (" + known + ")");
      continue;
    }
    if (auto ref = parse_image_ref(*block, lamp, Need::Required))
      refs[lamp] = *ref;
  }
}

void ManifestParser::check_image_coverage(const Node& block, const std::string& key,
                                          bool may_be_incomplete) {
  using Kind = FormatProblem::Kind;
  for (const auto& lamp : expected_lamps()) {
    if (block.value->contains(lamp))
      continue;
    const std::string why =
        may_be_incomplete ? " (not captured yet: the session is " + manifest_.state + ")" : "";
    fields_.problem("images." + key, "no image for lamp " + lamp + why,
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
