#pragma once

// The session folder (format "horizon-session/1", DESIGN.md "Formats"):
// what a capture produces and `horizon process` reads.

#include <array>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace horizon::pipeline {

inline constexpr const char* kSessionFormat = "horizon-session/1";

struct SessionLamp {
  std::string name;
  cv::Vec3d position_mm;
};

enum class Response { Linear, Srgb, Gamma };

struct CameraResponse {
  Response kind = Response::Linear;
  double gamma = 1.0;  // when kind == Gamma
};

struct SessionCamera {
  CameraResponse response;
  double black_level = 0.0;  // fraction of full scale
  double exposure_us = 0.0;
  double gain = 1.0;
};

struct CheckerboardGeometry {
  std::string image = "checkerboard.png";
  int inner_cols = 0;  // inner corners along a row ("inner_corners": [cols, rows])
  int inner_rows = 0;
  double square_mm = 0.0;
};

struct SessionGeometry {
  std::optional<CheckerboardGeometry> checkerboard;
  std::optional<cv::Matx33d> homography_px_to_mm;  // takes precedence when present
};

struct ImageRef {
  std::string file;    // relative to the session folder, never escaping it
  std::string sha256;  // lower-case hex of the file's bytes
};

struct SessionManifest {
  std::string format = kSessionFormat;
  std::string id;
  std::string created;             // ISO 8601 UTC
  std::string state = "complete";  // capturing | interrupted | complete | failed
  std::vector<SessionLamp> lamps;
  SessionCamera camera;
  SessionGeometry geometry;
  std::map<std::string, ImageRef> white;   // by lamp name
  std::map<std::string, ImageRef> target;  // by lamp name
  std::optional<ImageRef> dark;
  std::optional<ImageRef> checkerboard_image;  // mirrors geometry.checkerboard.image
  // Every key of session.json this struct does not model, kept on rewrite.
  nlohmann::json extra = nlohmann::json::object();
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

// One thing wrong with a session or maps folder, naming the file.
struct FormatProblem {
  std::string file;     // e.g. "target/N.png" or "session.json"
  std::string message;  // e.g. "sha256 mismatch: session.json says 3a.., file is 9f.."
};

// Parses session.json text (no image access). Throws FormatError.
SessionManifest parse_session_manifest(const std::string& json_text);
nlohmann::json session_manifest_to_json(const SessionManifest& manifest);

// Every problem with a session folder (manifest, files, checksums, sizes,
// bit depths, paths escaping the folder); empty when it is sound.
std::vector<FormatProblem> check_session(const std::filesystem::path& folder);

// Reads and verifies a whole session; throws FormatError listing every problem.
Session read_session(const std::filesystem::path& folder);

// Writes images (PNG, at the paths named in the manifest, defaulting to the
// DESIGN.md layout), fills in their sha256 and writes session.json last.
// Every file is written atomically. Returns the manifest as written.
SessionManifest write_session(const std::filesystem::path& folder, SessionManifest manifest,
                              const SessionImages& images);

}  // namespace horizon::pipeline
