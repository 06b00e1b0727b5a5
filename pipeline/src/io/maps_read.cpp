// Reading a maps folder: maps.json, then every image it names.

#include <fstream>
#include <sstream>

#include "horizon/pipeline/io/maps.hpp"
#include "image_files.hpp"
#include "maps_encoding.hpp"
#include "maps_manifest.hpp"

namespace horizon::pipeline {
namespace {

namespace fs = std::filesystem;
using io_detail::PixelFormat;

std::optional<std::string> read_maps_text(const fs::path& folder,
                                          std::vector<FormatProblem>& problems) {
  const fs::path file = folder / kMapsManifestFile;
  std::error_code error;
  if (!fs::is_regular_file(file, error)) {
    problems.push_back({kMapsManifestFile, "missing: no maps.json in " + folder.string()});
    return std::nullopt;
  }
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) {
    problems.push_back({kMapsManifestFile, "cannot be read"});
    return std::nullopt;
  }
  return text.str();
}

// Reads one stored map and checks it has the size maps.json declares.
cv::Mat read_map_image(const fs::path& folder, const Maps& maps, const std::string& file,
                       PixelFormat format, std::vector<FormatProblem>& problems) {
  if (file.empty())
    return {};  // its entry in maps.json is unusable, and already reported
  auto image =
      io_detail::read_image_file(folder, {file, std::nullopt, kMapsManifestFile, format}, problems);
  if (!image)
    return {};
  const cv::Size declared(maps.width, maps.height);
  if (image->size() != declared) {
    problems.push_back({file, "the image is " + io_detail::size_text(image->size()) +
                                  ", but maps.json says " + io_detail::size_text(declared)});
    return {};
  }
  return *image;
}

void read_map_images(const fs::path& folder, Maps& maps, std::vector<FormatProblem>& problems) {
  for (auto& map : maps.directions) {
    cv::Mat stored = read_map_image(folder, maps, map.file, PixelFormat::Grey16, problems);
    if (!stored.empty())
      map.elevation_deg = io_detail::decode_elevation(stored);
  }
  cv::Mat normals = read_map_image(folder, maps, maps.normals_file, PixelFormat::Rgb16, problems);
  if (!normals.empty())
    maps.normals = io_detail::decode_normals(normals);
  cv::Mat albedo = read_map_image(folder, maps, maps.albedo_file, PixelFormat::Grey16, problems);
  if (!albedo.empty())
    maps.albedo = io_detail::decode_albedo(albedo, maps.albedo_scale);
}

}  // namespace

Maps parse_maps_manifest(const std::string& json_text) {
  std::vector<FormatProblem> problems;
  Maps maps = io_detail::maps_from_text(json_text, problems);
  if (!problems.empty())
    throw FormatError(problems);
  return maps;
}

Maps read_maps(const fs::path& folder) {
  std::vector<FormatProblem> problems;
  const auto text = read_maps_text(folder, problems);
  Maps maps;
  if (text) {
    maps = io_detail::maps_from_text(*text, problems);
    // Without a valid size there is nothing to check the images against.
    if (maps.width > 0 && maps.height > 0)
      read_map_images(folder, maps, problems);
  }
  if (!problems.empty())
    throw FormatError(problems);
  return maps;
}

}  // namespace horizon::pipeline
