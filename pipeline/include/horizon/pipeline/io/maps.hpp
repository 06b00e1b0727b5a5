#pragma once

// The maps folder (format "horizon-maps/1", DESIGN.md "Formats"):
// what `horizon process SESSION --out DIR` writes.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace horizon::pipeline {

inline constexpr const char* kMapsFormat = "horizon-maps/1";

struct HorizonMap {
  std::string name;       // N, NE, ... NW
  double azimuth_deg;     // compass bearing
  cv::Mat elevation_deg;  // CV_32FC1, 0..90
};

struct Maps {
  int width = 0;
  int height = 0;
  cv::Matx33d homography_px_to_mm = cv::Matx33d::eye();
  std::vector<HorizonMap> directions;  // may be empty before horizon maps exist
  cv::Mat normals;                     // CV_32FC3, (n_x, n_y, n_z) world frame, unit
  cv::Mat albedo;                      // CV_32FC1, 1.0 = white reference
  double albedo_scale = 2.0;           // stored value/65535 * scale = albedo
  std::string session_id;
  std::string session_sha256;  // of session.json
  std::string pipeline_version;
  nlohmann::json pipeline_parameters = nlohmann::json::object();
  nlohmann::json extra = nlohmann::json::object();  // unknown keys, kept on rewrite
};

// Writes maps.json and the PNGs (16-bit; normals as RGB in that channel order),
// each atomically, maps.json last.
void write_maps(const std::filesystem::path& folder, const Maps& maps);

// Reads and verifies a maps folder; throws FormatError listing every problem.
Maps read_maps(const std::filesystem::path& folder);

}  // namespace horizon::pipeline
