#pragma once

// Reading and writing the PNG (and, on read, TIFF) images of both folders.

#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "horizon/pipeline/io/format_error.hpp"

namespace horizon::pipeline::io_detail {

enum class PixelFormat {
  Grey8or16,  // session images
  Grey16,     // horizon and albedo maps
  Rgb16,      // normal maps
};

struct ImageFileSpec {
  std::string file;                   // relative to the folder, as in the manifest
  std::optional<std::string> sha256;  // checked when given
  std::string manifest;               // "session.json", named in mismatch messages
  PixelFormat format;
};

// Reads, checks and decodes one image (OpenCV channel order: BGR for colour).
// Every problem found is recorded against spec.file; returns nothing unless
// the image is usable.
std::optional<cv::Mat> read_image_file(const std::filesystem::path& folder,
                                       const ImageFileSpec& spec,
                                       std::vector<FormatProblem>& problems);

// PNG bytes of `image` with fixed settings, so equal images give equal bytes.
std::vector<unsigned char> encode_png(const cv::Mat& image);

// An image encoded and checked before anything is written, and where it goes.
struct EncodedImage {
  std::string file;  // relative to the folder
  std::vector<unsigned char> png;
};

// "16x12 px"
std::string size_text(const cv::Size& size);

// Writes `bytes` at folder/file atomically, creating parent folders.
void write_folder_file(const std::filesystem::path& folder, const std::string& file,
                       const std::vector<unsigned char>& bytes);

}  // namespace horizon::pipeline::io_detail
