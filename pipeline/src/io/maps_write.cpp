// Writing a maps folder: the images first, maps.json last, all atomically,
// and nothing at all unless everything checks out first.

#include "horizon/pipeline/io/atomic_file.hpp"
#include "horizon/pipeline/io/maps.hpp"
#include "image_files.hpp"
#include "json_fields.hpp"
#include "maps_encoding.hpp"
#include "maps_manifest.hpp"

namespace horizon::pipeline {
namespace {

namespace fs = std::filesystem;

using io_detail::EncodedImage;

// Checks one in-memory map against the declared size and type, then encodes it.
class MapsEncoder {
 public:
  explicit MapsEncoder(const Maps& maps) : size_(maps.width, maps.height) {}

  template <typename Encode>
  void add(const std::string& file, const cv::Mat& values, int type, const std::string& what,
           Encode encode) {
    if (!usable(file, values, type, what))
      return;
    encoded_.push_back({file, io_detail::encode_png(encode(values))});
  }

  std::vector<EncodedImage>& encoded() { return encoded_; }
  std::vector<FormatProblem>& problems() { return problems_; }

 private:
  bool usable(const std::string& file, const cv::Mat& values, int type, const std::string& what) {
    if (values.type() != type || values.size() != size_) {
      const std::string channels = type == CV_32FC3 ? "3-channel" : "1-channel";
      problems_.push_back({file, "the " + what + " must be a " + io_detail::size_text(size_) + " " +
                                     channels + " float image (width and height of the maps)"});
      return false;
    }
    if (!cv::checkRange(values)) {
      problems_.push_back({file, "the " + what + " contains NaN or infinite values"});
      return false;
    }
    return true;
  }

  cv::Size size_;
  std::vector<EncodedImage> encoded_;
  std::vector<FormatProblem> problems_;
};

std::vector<EncodedImage> encode_maps(const Maps& maps, std::vector<FormatProblem>& problems) {
  MapsEncoder encoder(maps);
  for (const auto& map : maps.directions)
    encoder.add(io_detail::horizon_file(map), map.elevation_deg, CV_32FC1,
                "horizon map " + map.name, &io_detail::encode_elevation);
  encoder.add(maps.normals_file, maps.normals, CV_32FC3, "normal map", &io_detail::encode_normals);
  encoder.add(maps.albedo_file, maps.albedo, CV_32FC1, "albedo map", [&](const cv::Mat& albedo) {
    return io_detail::encode_albedo(albedo, maps.albedo_scale);
  });
  problems = std::move(encoder.problems());
  return std::move(encoder.encoded());
}

}  // namespace

void write_maps(const fs::path& folder, const Maps& maps) {
  std::vector<FormatProblem> problems;
  const std::string text =
      io_detail::manifest_text(io_detail::maps_to_json(maps), kMapsManifestFile, problems);
  // The reader's own rules, on the exact text to be written.
  if (!text.empty())
    io_detail::maps_from_text(text, problems);
  std::vector<FormatProblem> image_problems;
  const auto encoded =
      problems.empty() ? encode_maps(maps, image_problems) : std::vector<EncodedImage>{};
  problems.insert(problems.end(), image_problems.begin(), image_problems.end());
  if (!problems.empty())
    throw FormatError(problems);
  fs::create_directories(folder);
  for (const auto& image : encoded)
    io_detail::write_folder_file(folder, image.file, image.png);
  write_file_atomically(folder / kMapsManifestFile, text);
}

void write_maps_manifest(const fs::path& folder, const Maps& maps) {
  std::vector<FormatProblem> problems;
  const std::string text =
      io_detail::manifest_text(io_detail::maps_to_json(maps), kMapsManifestFile, problems);
  if (!text.empty())
    io_detail::maps_from_text(text, problems);
  if (!problems.empty())
    throw FormatError(problems);
  write_file_atomically(folder / kMapsManifestFile, text);
}

}  // namespace horizon::pipeline
