#pragma once

// Shared test fixtures for the formats module: a small valid session and
// maps set, a scratch folder, and file helpers.

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "horizon/pipeline/io/maps.hpp"
#include "horizon/pipeline/io/session.hpp"
#include "scratch_dir.hpp"

namespace horizon::pipeline::testing {

using horizon::testing::ScratchDir;

inline const cv::Size kTinySize{16, 12};

// Eight lamps 45 degrees up, 700 mm from the origin, at the standard azimuths.
std::vector<SessionLamp> standard_lamps();
// A complete session manifest (checkerboard geometry, dark frame) without checksums.
SessionManifest tiny_manifest();
// Its images: 16-bit white, target and dark frames, an 8-bit checkerboard.
SessionImages tiny_images();
// Horizon, normal and albedo maps of kTinySize for all eight directions.
Maps tiny_maps();

std::string read_text(const std::filesystem::path& file);
std::vector<unsigned char> read_bytes(const std::filesystem::path& file);
void write_bytes(const std::filesystem::path& file, const std::vector<unsigned char>& bytes);
void write_text(const std::filesystem::path& file, const std::string& text);

// Rewrites folder/<manifest_file> after `edit` changed its JSON.
void edit_json(const std::filesystem::path& file, const std::function<void(nlohmann::json&)>& edit);

// Replaces an image of a session with other bytes and records their sha256
// in session.json, so only the bytes' own defect is left to find.
void replace_session_image(const std::filesystem::path& folder, const std::string& entry_pointer,
                           const std::vector<unsigned char>& bytes);

// Every regular file under `folder`, relative, sorted.
std::vector<std::string> list_files(const std::filesystem::path& folder);

// True when both images have the same size, type and pixels.
bool identical(const cv::Mat& a, const cv::Mat& b);

}  // namespace horizon::pipeline::testing

namespace horizon::pipeline {
// Readable failure messages from gtest.
void PrintTo(const FormatProblem& problem, std::ostream* out);
void PrintTo(const SessionManifest& manifest, std::ostream* out);
}  // namespace horizon::pipeline
