#include "fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <opencv2/core.hpp>
#include <sstream>

#include "horizon/pipeline/io/directions.hpp"
#include "horizon/pipeline/io/sha256.hpp"

namespace horizon::pipeline::testing {
namespace fs = std::filesystem;

std::vector<SessionLamp> standard_lamps() {
  std::vector<SessionLamp> lamps;
  for (const auto& direction : kStandardDirections) {
    const double azimuth = direction.azimuth_deg * std::numbers::pi / 180.0;
    const double across = 495.0;  // 700 mm at 45 degrees elevation
    lamps.push_back({direction.name,
                     cv::Vec3d(std::round(across * std::sin(azimuth) * 10) / 10,
                               std::round(across * std::cos(azimuth) * 10) / 10, 495.0),
                     nlohmann::json::object()});
  }
  return lamps;
}

SessionManifest tiny_manifest() {
  SessionManifest manifest;
  manifest.id = "2026-12-14T103107-tiny";
  manifest.created = "2026-12-14T10:31:07Z";
  manifest.lamps = standard_lamps();
  manifest.camera = {{Response::Gamma, 2.2}, 0.01, 20000, 1.5};
  manifest.geometry.checkerboard = CheckerboardGeometry{kDefaultCheckerboardFile, 3, 2, 4.0, ""};
  return manifest;
}

namespace {

// A smooth 16-bit ramp with a per-image offset, so no two images are equal.
cv::Mat ramp(int offset) {
  cv::Mat image(kTinySize, CV_16UC1);
  for (int row = 0; row < image.rows; ++row) {
    for (int col = 0; col < image.cols; ++col)
      image.at<std::uint16_t>(row, col) = static_cast<std::uint16_t>(offset + 97 * col + 331 * row);
  }
  return image;
}

cv::Mat checkerboard() {
  cv::Mat image(kTinySize, CV_8UC1);
  for (int row = 0; row < image.rows; ++row) {
    for (int col = 0; col < image.cols; ++col)
      image.at<std::uint8_t>(row, col) = ((row / 4 + col / 4) % 2) ? 230 : 20;
  }
  return image;
}

}  // namespace

SessionImages tiny_images() {
  SessionImages images;
  int offset = 30000;
  for (const auto& direction : kStandardDirections) {
    images.white[direction.name] = ramp(offset);
    images.target[direction.name] = ramp(offset / 3);
    offset += 1000;
  }
  images.dark = ramp(200);
  images.checkerboard = checkerboard();
  return images;
}

Maps tiny_maps() {
  Maps maps;
  maps.width = kTinySize.width;
  maps.height = kTinySize.height;
  maps.homography_px_to_mm = cv::Matx33d(0.5, 0, -4, 0, -0.5, 3, 0, 0, 1);
  cv::RNG rng(2001);  // its own generator, so the maps do not depend on other tests
  for (const auto& direction : kStandardDirections) {
    cv::Mat elevation(kTinySize, CV_32FC1);
    rng.fill(elevation, cv::RNG::UNIFORM, 0.0, 90.0);
    maps.directions.push_back({direction.name, direction.azimuth_deg, elevation, "", {}});
  }
  maps.normals = cv::Mat(kTinySize, CV_32FC3, cv::Scalar(0.6f, -0.48f, 0.64f));
  maps.albedo = cv::Mat(kTinySize, CV_32FC1);
  rng.fill(maps.albedo, cv::RNG::UNIFORM, 0.0, 1.9);
  maps.session_id = "2026-12-14T103107-tiny";
  maps.session_sha256 = sha256_hex(std::string_view("session.json"));
  maps.pipeline_version = "0.1.0";
  maps.pipeline_parameters = {{"shadow_min_area_px", 12}};
  return maps;
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<unsigned char> read_bytes(const fs::path& file) {
  const std::string text = read_text(file);
  return {text.begin(), text.end()};
}

void write_bytes(const fs::path& file, const std::vector<unsigned char>& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

void write_text(const fs::path& file, const std::string& text) {
  write_bytes(file, {text.begin(), text.end()});
}

void edit_json(const fs::path& file, const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json document = nlohmann::json::parse(read_text(file));
  edit(document);
  write_text(file, document.dump(2));
}

void replace_session_image(const fs::path& folder, const std::string& entry_pointer,
                           const std::vector<unsigned char>& bytes) {
  const nlohmann::json::json_pointer pointer(entry_pointer);
  const nlohmann::json document = nlohmann::json::parse(read_text(folder / "session.json"));
  const std::string file = document[pointer]["file"];
  write_bytes(folder / file, bytes);
  edit_json(folder / "session.json",
            [&](nlohmann::json& edited) { edited[pointer]["sha256"] = sha256_hex(bytes); });
}

std::vector<std::string> list_files(const fs::path& folder) {
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (entry.is_regular_file())
      files.push_back(entry.path().lexically_relative(folder).string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

bool identical(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type())
    return false;
  cv::Mat difference;
  cv::absdiff(a, b, difference);
  return cv::countNonZero(difference.reshape(1)) == 0;
}

}  // namespace horizon::pipeline::testing

namespace horizon::pipeline {

void PrintTo(const FormatProblem& problem, std::ostream* out) {
  *out << "{" << problem.file << ": " << problem.message
       << (problem.kind == FormatProblem::Kind::Incomplete ? " [incomplete]" : "") << "}";
}

void PrintTo(const SessionManifest& manifest, std::ostream* out) {
  *out << session_manifest_to_json(manifest).dump(2);
}

}  // namespace horizon::pipeline
