// session.json as written, and the public parse entry point.

#include "horizon/pipeline/io/session.hpp"
#include "json_fields.hpp"
#include "session_manifest.hpp"

namespace horizon::pipeline {
namespace {

using io_detail::json;

json lamp_to_json(const SessionLamp& lamp) {
  json entry{{"name", lamp.name},
             {"position_mm", {lamp.position_mm[0], lamp.position_mm[1], lamp.position_mm[2]}}};
  io_detail::merge_unknown_keys(entry, lamp.extra);
  return entry;
}

json response_to_json(const CameraResponse& response) {
  switch (response.kind) {
    case Response::Linear:
      return "linear";
    case Response::Srgb:
      return "srgb";
    case Response::Gamma:
      return {{"gamma", response.gamma}};
  }
  return nullptr;
}

bool is_v2(const SessionManifest& manifest) {
  return manifest.format == kSessionFormatV2;
}

// Version 2 writes no exposure or gain it does not know (0); version 1
// always writes both, so the reader's rules refuse a 0 there.
json camera_to_json(const SessionCamera& camera, bool v2) {
  json block{{"response", response_to_json(camera.response)}, {"black_level", camera.black_level}};
  if (!v2 || camera.exposure_us != 0)
    block["exposure_us"] = camera.exposure_us;
  if (!v2 || camera.gain != 0)
    block["gain"] = camera.gain;
  return block;
}

json geometry_to_json(const SessionGeometry& geometry) {
  json block = json::object();
  if (const auto& board = geometry.checkerboard) {
    block["checkerboard"] = {{"image", board->image},
                             {"sha256", board->sha256},
                             {"inner_corners", {board->inner_cols, board->inner_rows}},
                             {"square_mm", board->square_mm}};
  }
  if (geometry.homography_px_to_mm)
    block["homography_px_to_mm"] = io_detail::homography_to_json(*geometry.homography_px_to_mm);
  return block;
}

json ref_to_json(const ImageRef& ref) {
  return {{"file", ref.file}, {"sha256", ref.sha256}};
}

json lamp_images_to_json(const std::map<std::string, ImageRef>& refs) {
  json block = json::object();
  for (const auto& [lamp, ref] : refs)
    block[lamp] = ref_to_json(ref);
  return block;
}

json images_to_json(const SessionManifest& manifest) {
  json block{{"target", lamp_images_to_json(manifest.target)}};
  // A session without a white reference has no images.white at all, so a
  // reader cannot mistake it for one whose white images went missing.
  if (!is_v2(manifest) || manifest.white_reference == WhiteReference::Images ||
      !manifest.white.empty())
    block["white"] = lamp_images_to_json(manifest.white);
  if (manifest.dark)
    block["dark"] = ref_to_json(*manifest.dark);
  return block;
}

}  // namespace

json session_manifest_to_json(const SessionManifest& manifest) {
  json lamps = json::array();
  for (const auto& lamp : manifest.lamps)
    lamps.push_back(lamp_to_json(lamp));
  json document{{"format", manifest.format},
                {"id", manifest.id},
                {"created", manifest.created},
                {"state", manifest.state},
                {"lamps", lamps},
                {"camera", camera_to_json(manifest.camera, is_v2(manifest))},
                {"geometry", geometry_to_json(manifest.geometry)},
                {"images", images_to_json(manifest)}};
  if (is_v2(manifest))
    document["white_reference"] =
        manifest.white_reference == WhiteReference::Images ? "images" : "none";
  io_detail::merge_unknown_keys(document, manifest.extra);
  return document;
}

SessionManifest parse_session_manifest(const std::string& json_text) {
  std::vector<FormatProblem> problems;
  SessionManifest manifest = io_detail::manifest_from_text(json_text, problems);
  if (io_detail::has_blocking_problem(problems, true))
    throw FormatError(problems);
  return manifest;
}

bool is_known_session_format(const std::string& format) {
  return format == kSessionFormat || format == kSessionFormatV2;
}

std::string default_white_file(const std::string& lamp) {
  return "white/" + lamp + ".png";
}
std::string default_target_file(const std::string& lamp) {
  return "target/" + lamp + ".png";
}

}  // namespace horizon::pipeline
