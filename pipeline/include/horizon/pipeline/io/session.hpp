#pragma once

// The session folder (formats "horizon-session/1" and "horizon-session/2",
// DESIGN.md "Formats" and docs/formats.md): what a capture or an import
// produces and `horizon process` reads.

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "horizon/pipeline/io/format_error.hpp"

namespace horizon::pipeline {

// Version 1 is what the daemon captures: the eight standard lamps, each with a
// white reference. Version 2 is what `horizon import` writes: any three or
// more uniquely named lamps, a white reference or explicitly none, and camera
// settings that may be unknown. A version-1 reader refuses version 2 rather
// than misread it (docs/formats.md, "Versions").
inline constexpr const char* kSessionFormat = "horizon-session/1";
inline constexpr const char* kSessionFormatV2 = "horizon-session/2";
inline constexpr const char* kSessionManifestFile = "session.json";

// Whether `format` is a version this code reads.
bool is_known_session_format(const std::string& format);

// Every struct below keeps the keys of session.json it does not model in
// `extra` (nested objects included), so a rewrite never loses them.

struct SessionLamp {
  // N, NE, ... NW in version 1; in version 2 any unique name of letters,
  // digits, '-', '_' and '.' (it names the lamp's image files).
  std::string name;
  cv::Vec3d position_mm;
  nlohmann::json extra = nlohmann::json::object();

  bool operator==(const SessionLamp&) const = default;
};

enum class Response { Linear, Srgb, Gamma };

struct CameraResponse {
  Response kind = Response::Linear;
  double gamma = 1.0;  // when kind == Gamma

  bool operator==(const CameraResponse&) const = default;
};

struct SessionCamera {
  CameraResponse response;
  double black_level = 0.0;  // fraction of full scale, in [0, 1)
  // Required (> 0) in version 1; version 2 may leave them unknown, which
  // reads back as 0 and is written as an absent key.
  double exposure_us = 0.0;
  double gain = 1.0;

  bool operator==(const SessionCamera&) const = default;
};

struct CheckerboardGeometry {
  std::string image = "checkerboard.png";
  int inner_cols = 0;  // inner corners along a row ("inner_corners": [cols, rows])
  int inner_rows = 0;
  double square_mm = 0.0;
  // Checksum of `image`, stored as geometry.checkerboard.sha256 next to the
  // path it belongs to (an addition to DESIGN.md's keys).
  std::string sha256;

  bool operator==(const CheckerboardGeometry&) const = default;
};

struct SessionGeometry {
  std::optional<CheckerboardGeometry> checkerboard;
  std::optional<cv::Matx33d> homography_px_to_mm;  // takes precedence when present

  bool operator==(const SessionGeometry&) const = default;
};

struct ImageRef {
  std::string file;    // relative to the session folder, never escaping it
  std::string sha256;  // lower-case hex of the file's bytes

  bool operator==(const ImageRef&) const = default;
};

// Whether the session has white reference images. Version 1 always has;
// version 2 says so in "white_reference": "images" or "none".
enum class WhiteReference { Images, None };

struct SessionManifest {
  std::string format = kSessionFormat;
  std::string id;
  std::string created;             // ISO 8601 UTC, e.g. 2026-12-14T10:31:07Z
  std::string state = "complete";  // capturing | interrupted | complete | failed
  std::vector<SessionLamp> lamps;
  SessionCamera camera;
  SessionGeometry geometry;
  WhiteReference white_reference = WhiteReference::Images;
  std::map<std::string, ImageRef> white;   // by lamp name; empty when None
  std::map<std::string, ImageRef> target;  // by lamp name
  std::optional<ImageRef> dark;
  // Every other key of session.json, at any depth (e.g. camera.model,
  // images.white.N.captured_at), kept on rewrite.
  nlohmann::json extra = nlohmann::json::object();

  bool operator==(const SessionManifest&) const = default;
};

// Images as stored: CV_8UC1 or CV_16UC1, all the same size.
struct SessionImages {
  std::map<std::string, cv::Mat> white;   // by lamp name
  std::map<std::string, cv::Mat> target;  // by lamp name
  cv::Mat dark;                           // empty when absent
  cv::Mat checkerboard;                   // empty when absent
};

struct Session {
  std::filesystem::path folder;
  SessionManifest manifest;
  SessionImages images;
};

// Where write_session puts an image the manifest does not place itself.
std::string default_white_file(const std::string& lamp);   // white/<LAMP>.png
std::string default_target_file(const std::string& lamp);  // target/<LAMP>.png
inline constexpr const char* kDefaultDarkFile = "dark.png";
inline constexpr const char* kDefaultCheckerboardFile = "checkerboard.png";

// Parses session.json text (no image access). Throws FormatError listing every
// problem; problems of kind Incomplete (targets not yet captured in a session
// that is not "complete") are not thrown.
SessionManifest parse_session_manifest(const std::string& json_text);
nlohmann::json session_manifest_to_json(const SessionManifest& manifest);

// Every problem with a session folder (manifest, files, checksums, sizes,
// bit depths, paths escaping the folder); empty when it is sound. Missing
// target images of an unfinished session come back as Kind::Incomplete.
std::vector<FormatProblem> check_session(const std::filesystem::path& folder);

struct ReadSessionOptions {
  // Accept a session that is not "complete" and lacks some target images
  // (Incomplete problems); their entries are simply absent from the result.
  bool allow_incomplete = false;
};

// Reads and verifies a whole session; throws FormatError listing every problem.
Session read_session(const std::filesystem::path& folder, ReadSessionOptions options = {});

// Writes images (PNG, at the paths named in the manifest, defaulting to the
// DESIGN.md layout), fills in their sha256 and writes session.json last.
// Every manifest image entry must have its image in `images` and vice versa.
// Everything is checked before the first byte is written; every file is
// written atomically. Returns the manifest as written.
SessionManifest write_session(const std::filesystem::path& folder, SessionManifest manifest,
                              const SessionImages& images);

// The two steps of write_session, for writers that add images one at a time
// (the daemon's session store): encode one image as PNG at `file` (relative
// to `folder`, parent folders created) and return its entry...
ImageRef write_session_image(const std::filesystem::path& folder, const std::string& file,
                             const cv::Mat& image);
// ...then validate the manifest and replace session.json atomically.
void write_session_manifest(const std::filesystem::path& folder, const SessionManifest& manifest);
// The text write_session_manifest writes, validated by the reader's own rules
// (FormatError otherwise), for a writer that puts the file in place itself.
std::string session_manifest_text(const SessionManifest& manifest);

}  // namespace horizon::pipeline
