#pragma once

// The maps folder (format "horizon-maps/1", DESIGN.md "Formats" and
// docs/formats.md): what `horizon process SESSION --out DIR` writes.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "horizon/pipeline/io/format_error.hpp"

namespace horizon::pipeline {

inline constexpr const char* kMapsFormat = "horizon-maps/1";
inline constexpr const char* kMapsManifestFile = "maps.json";

struct HorizonMap {
  std::string name;                                 // N, NE, ... NW
  double azimuth_deg;                               // compass bearing, the standard one for `name`
  cv::Mat elevation_deg;                            // CV_32FC1, 0..90
  std::string file;                                 // empty: horizon/<name>.png
  nlohmann::json extra = nlohmann::json::object();  // unknown keys of its entry
};

struct Maps {
  int width = 0;
  int height = 0;
  cv::Matx33d homography_px_to_mm = cv::Matx33d::eye();
  std::vector<HorizonMap> directions;  // may be empty before horizon maps exist
  cv::Mat normals;                     // CV_32FC3, (n_x, n_y, n_z) world frame, unit
  cv::Mat albedo;                      // CV_32FC1, 1.0 = white reference
  double albedo_scale = 2.0;           // stored value/65535 * scale = albedo
  std::string normals_file = "normals.png";
  std::string albedo_file = "albedo.png";
  std::string session_id;
  std::string session_sha256;  // of session.json
  std::string pipeline_version;
  nlohmann::json pipeline_parameters = nlohmann::json::object();
  // Unknown keys of maps.json at any depth (directions' entries excepted),
  // kept on rewrite.
  nlohmann::json extra = nlohmann::json::object();
};

// Writes the PNGs (16-bit; normals as RGB in that channel order) and
// maps.json last, each atomically, after checking everything. Values are
// clamped to what the encoding can hold: elevations to [0, 90], normal
// components to [-1, 1], albedo to [0, albedo_scale]; NaN or infinite values
// are refused (FormatError).
void write_maps(const std::filesystem::path& folder, const Maps& maps);

// Rewrites only maps.json of a folder write_maps wrote, e.g. with the hash of
// a session.json that changed state since (the images are not touched).
void write_maps_manifest(const std::filesystem::path& folder, const Maps& maps);

// Reads and verifies a maps folder; throws FormatError listing every problem.
Maps read_maps(const std::filesystem::path& folder);

// Parses maps.json text (no image access; the maps' images stay empty).
// Throws FormatError listing every problem.
Maps parse_maps_manifest(const std::string& json_text);

}  // namespace horizon::pipeline
