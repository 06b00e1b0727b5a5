#pragma once

// `horizon import`: a dome capture (a folder of images and a light file)
// made into a session folder (docs/formats.md, "Importing a dome capture").

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "horizon/pipeline/io/compass_pick.hpp"
#include "horizon/pipeline/io/light_file.hpp"
#include "horizon/pipeline/io/session.hpp"

namespace horizon::pipeline {

// Where a light given only as a direction is placed: 1 km away. Across a
// 200 mm target its direction then changes by 1e-4 rad (0.006 degrees) and
// its inverse-square fall-off by 0.04 %, below an 8-bit camera's step, so
// the pipeline treats it as the directional light the file describes, while
// every position stays an ordinary finite number.
inline constexpr double kDirectionalDistanceMm = 1.0e6;

enum class ImportPick { Compass, All };

struct ImportCheckerboard {
  std::filesystem::path image;
  int inner_cols = 0;
  int inner_rows = 0;
  double square_mm = 0.0;
};

struct ImportRequest {
  std::filesystem::path images_dir;
  std::filesystem::path light_file;
  std::filesystem::path out;  // the session folder; must not exist
  ImportPick pick = ImportPick::Compass;
  double distance_mm = kDirectionalDistanceMm;
  std::optional<std::filesystem::path> white_dir;
  // Exactly one of these two gives the geometry.
  std::optional<double> mm_per_px;
  std::optional<ImportCheckerboard> checkerboard;
  std::optional<CameraResponse> response;  // default_response() of the images when absent
  std::string created;                     // ISO 8601 UTC; the current time when empty
  // Called with the checkerboard image, converted, before anything is
  // written; throws (ImportError) when the board cannot be found. The
  // pipeline's detector lives outside this module, so the caller brings it.
  std::function<void(const cv::Mat&, const ImportCheckerboard&)> check_checkerboard;
};

// One lamp of the session and where it came from.
struct ImportedLamp {
  std::string name;
  std::string source_file;  // the image's file name in images_dir
  LightAngles angles;
  cv::Vec3d position_mm;
  std::optional<CompassPick> pick;  // with --pick compass
};

struct ImportReport {
  SessionManifest manifest;  // as written
  std::vector<ImportedLamp> lamps;
  std::string matched_by;             // "name" or "order"
  std::vector<std::string> warnings;  // picks far from their direction, hints
};

// The image files of a folder that an import reads (.jpg .jpeg .png .tif
// .tiff, any case; hidden files skipped), sorted by name.
std::vector<std::filesystem::path> image_files_in(const std::filesystem::path& folder);

// Reads, checks, converts and writes; the session appears at request.out
// only when complete (it is built in a hidden folder beside it and renamed).
// Throws ImportError for bad input, std::system_error for a failing disk.
ImportReport import_capture(const ImportRequest& request);

}  // namespace horizon::pipeline
