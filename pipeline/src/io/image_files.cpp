#include "image_files.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "folder_paths.hpp"
#include "horizon/pipeline/io/atomic_file.hpp"
#include "horizon/pipeline/io/sha256.hpp"

namespace horizon::pipeline::io_detail {
namespace fs = std::filesystem;
namespace {

using Bytes = std::vector<unsigned char>;

class ImageChecks {
 public:
  ImageChecks(const ImageFileSpec& spec, std::vector<FormatProblem>& problems)
      : spec_(spec), problems_(problems) {}

  void problem(const std::string& message) { problems_.push_back({spec_.file, message}); }

  std::optional<Bytes> read_bytes(const fs::path& folder);
  void check_sha256(const Bytes& bytes);
  std::optional<cv::Mat> decode(const Bytes& bytes);
  bool check_pixels(const cv::Mat& image);

 private:
  const ImageFileSpec& spec_;
  std::vector<FormatProblem>& problems_;
};

std::optional<Bytes> ImageChecks::read_bytes(const fs::path& folder) {
  const fs::path path = folder / spec_.file;
  std::error_code error;
  if (!fs::exists(path, error)) {
    problem("file not found (" + spec_.manifest + " lists it)");
    return std::nullopt;
  }
  if (auto escape = symlink_escape_problem(folder, spec_.file)) {
    problem(*escape);
    return std::nullopt;
  }
  if (!fs::is_regular_file(path, error)) {
    problem("not a regular file");
    return std::nullopt;
  }
  const auto size = fs::file_size(path, error);
  std::ifstream in(path, std::ios::binary);
  if (error || !in) {
    problem("cannot be opened: " + (error ? error.message() : std::strerror(errno)));
    return std::nullopt;
  }
  Bytes bytes(size);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!in) {
    problem(std::string("cannot be read: ") + std::strerror(errno));
    return std::nullopt;
  }
  return bytes;
}

std::string abbreviated(const std::string& sha256) {
  return sha256.substr(0, 12) + "...";
}

void ImageChecks::check_sha256(const Bytes& bytes) {
  if (!spec_.sha256)
    return;
  const std::string actual = sha256_hex(bytes);
  if (actual != *spec_.sha256)
    problem("sha256 mismatch: " + spec_.manifest + " says " + abbreviated(*spec_.sha256) +
            ", the file's is " + abbreviated(actual) +
            " (changed or corrupted since it was written)");
}

bool has_prefix(const Bytes& bytes, std::initializer_list<unsigned char> prefix) {
  return bytes.size() >= prefix.size() && std::equal(prefix.begin(), prefix.end(), bytes.begin());
}

bool is_png_or_tiff(const Bytes& bytes) {
  return has_prefix(bytes, {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'}) ||
         has_prefix(bytes, {'I', 'I', 42, 0}) || has_prefix(bytes, {'M', 'M', 0, 42});
}

std::optional<cv::Mat> ImageChecks::decode(const Bytes& bytes) {
  if (!is_png_or_tiff(bytes)) {
    problem("not a PNG or TIFF image");
    return std::nullopt;
  }
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    image.release();  // reported below like any other undecodable file
  }
  if (image.empty()) {
    problem("cannot be decoded as an image (corrupt or truncated)");
    return std::nullopt;
  }
  return image;
}

std::string depth_text(int depth) {
  switch (depth) {
    case CV_8U:
      return "8-bit";
    case CV_16U:
      return "16-bit";
    case CV_32F:
      return "32-bit float";
    default:
      return "unsupported-depth";
  }
}

std::string wanted_text(PixelFormat format) {
  switch (format) {
    case PixelFormat::Grey8or16:
      return "8- or 16-bit greyscale";
    case PixelFormat::Grey16:
      return "16-bit greyscale";
    case PixelFormat::Rgb16:
      return "16-bit RGB";
  }
  return "";
}

std::string found_text(const cv::Mat& image) {
  const int channels = image.channels();
  const std::string kind = channels == 1   ? "greyscale"
                           : channels == 3 ? "colour (3 channels)"
                                           : std::to_string(channels) + "-channel";
  return depth_text(image.depth()) + " " + kind;
}

bool ImageChecks::check_pixels(const cv::Mat& image) {
  const bool grey = image.channels() == 1;
  const bool depth16 = image.depth() == CV_16U;
  bool ok = false;
  switch (spec_.format) {
    case PixelFormat::Grey8or16:
      ok = grey && (depth16 || image.depth() == CV_8U);
      break;
    case PixelFormat::Grey16:
      ok = grey && depth16;
      break;
    case PixelFormat::Rgb16:
      ok = image.channels() == 3 && depth16;
      break;
  }
  if (!ok)
    problem("the image is " + found_text(image) + "; expected " + wanted_text(spec_.format));
  return ok;
}

}  // namespace

std::optional<cv::Mat> read_image_file(const fs::path& folder, const ImageFileSpec& spec,
                                       std::vector<FormatProblem>& problems) {
  ImageChecks checks(spec, problems);
  auto bytes = checks.read_bytes(folder);
  if (!bytes)
    return std::nullopt;
  checks.check_sha256(*bytes);
  auto image = checks.decode(*bytes);
  if (!image || !checks.check_pixels(*image))
    return std::nullopt;
  return image;
}

std::vector<unsigned char> encode_png(const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  // zlib level 1: a 2 MP 16-bit camera frame encodes in 0.24 s instead of
  // 1.16 s at level 6 for 4 % more bytes (sensor noise does not compress),
  // so storing keeps up with the camera (docs/performance.md).
  const std::vector<int> settings{cv::IMWRITE_PNG_COMPRESSION, 1};
  if (!cv::imencode(".png", image, bytes, settings))
    throw std::runtime_error("OpenCV could not encode a PNG image");
  return bytes;
}

std::string size_text(const cv::Size& size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height) + " px";
}

void write_folder_file(const fs::path& folder, const std::string& file,
                       const std::vector<unsigned char>& bytes) {
  const fs::path path = folder / file;
  fs::create_directories(path.parent_path());
  write_file_atomically(path, bytes);
}

}  // namespace horizon::pipeline::io_detail
