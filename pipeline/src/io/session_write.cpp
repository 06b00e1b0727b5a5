// Writing a session folder: images first, session.json last, all atomically,
// and nothing at all unless everything checks out first.

#include "folder_paths.hpp"
#include "horizon/pipeline/io/atomic_file.hpp"
#include "horizon/pipeline/io/directions.hpp"
#include "horizon/pipeline/io/session.hpp"
#include "horizon/pipeline/io/sha256.hpp"
#include "image_files.hpp"
#include "json_fields.hpp"
#include "session_manifest.hpp"

namespace horizon::pipeline {
namespace {

namespace fs = std::filesystem;

bool is_storable(const cv::Mat& image) {
  return !image.empty() && (image.type() == CV_8UC1 || image.type() == CV_16UC1);
}

using io_detail::EncodedImage;

// Checks what a writer hands over and encodes it, recording problems against
// the manifest keys or image files they concern.
class SessionEncoder {
 public:
  explicit SessionEncoder(SessionManifest& manifest) : manifest_(manifest) {}

  void encode(const SessionImages& images);
  std::vector<EncodedImage>& encoded() { return encoded_; }
  std::vector<FormatProblem>& problems() { return problems_; }

 private:
  void encode_lamp_images(const std::string& key, const std::map<std::string, cv::Mat>& images,
                          std::map<std::string, ImageRef>& refs,
                          std::string (*default_file)(const std::string&));
  void encode_dark(const cv::Mat& dark);
  void encode_checkerboard(const cv::Mat& checkerboard);
  std::optional<std::string> encode_one(const std::string& key, const std::string& file,
                                        const cv::Mat& image);

  SessionManifest& manifest_;
  std::vector<EncodedImage> encoded_;
  std::vector<FormatProblem> problems_;
  std::optional<cv::Size> size_;
};

void SessionEncoder::encode(const SessionImages& images) {
  encode_lamp_images("white", images.white, manifest_.white, &default_white_file);
  encode_lamp_images("target", images.target, manifest_.target, &default_target_file);
  encode_dark(images.dark);
  encode_checkerboard(images.checkerboard);
}

void SessionEncoder::encode_lamp_images(const std::string& key,
                                        const std::map<std::string, cv::Mat>& images,
                                        std::map<std::string, ImageRef>& refs,
                                        std::string (*default_file)(const std::string&)) {
  for (const auto& [lamp, ref] : refs) {
    if (!images.contains(lamp))
      problems_.push_back({ref.file, "images." + key + "." + lamp +
                                         " is in the manifest, but no image was given to write"});
  }
  for (const auto& [lamp, image] : images) {
    const auto known = refs.find(lamp);
    const std::string file = known != refs.end() ? known->second.file : default_file(lamp);
    if (auto sha256 = encode_one("images." + key + "." + lamp, file, image))
      refs[lamp] = ImageRef{file, *sha256};
  }
}

void SessionEncoder::encode_dark(const cv::Mat& dark) {
  if (dark.empty()) {
    if (manifest_.dark)
      problems_.push_back({manifest_.dark->file,
                           "images.dark is in the manifest, but no dark "
                           "image was given to write"});
    return;
  }
  const std::string file = manifest_.dark ? manifest_.dark->file : kDefaultDarkFile;
  if (auto sha256 = encode_one("images.dark", file, dark))
    manifest_.dark = ImageRef{file, *sha256};
}

void SessionEncoder::encode_checkerboard(const cv::Mat& checkerboard) {
  auto& board = manifest_.geometry.checkerboard;
  if (!board) {
    if (!checkerboard.empty())
      problems_.push_back({kDefaultCheckerboardFile,
                           "a checkerboard image was given, but the "
                           "manifest has no geometry.checkerboard"});
    return;
  }
  if (board->image.empty())
    board->image = kDefaultCheckerboardFile;
  if (checkerboard.empty()) {
    problems_.push_back({board->image,
                         "geometry.checkerboard names this image, but none was "
                         "given to write"});
    return;
  }
  if (auto sha256 = encode_one("geometry.checkerboard", board->image, checkerboard))
    board->sha256 = *sha256;
}

std::optional<std::string> SessionEncoder::encode_one(const std::string& key,
                                                      const std::string& file,
                                                      const cv::Mat& image) {
  if (!is_storable(image)) {
    problems_.push_back({file, key + ": expected a non-empty 8- or 16-bit greyscale image"});
    return std::nullopt;
  }
  if (size_ && *size_ != image.size()) {
    problems_.push_back({file, "the image is " + io_detail::size_text(image.size()) +
                                   ", but the first image is " + io_detail::size_text(*size_)});
    return std::nullopt;
  }
  size_ = image.size();
  encoded_.push_back({file, io_detail::encode_png(image)});
  return sha256_hex(encoded_.back().png);
}

// What session.json will hold, checked by the reader's own rules on the exact
// text that will be written (so NaN, which JSON cannot hold, is caught too).
std::string checked_manifest_text(const SessionManifest& manifest,
                                  std::vector<FormatProblem>& problems) {
  const std::string text =
      io_detail::manifest_text(session_manifest_to_json(manifest), kSessionManifestFile, problems);
  if (!text.empty())
    io_detail::manifest_from_text(text, problems);
  return text;
}

}  // namespace

ImageRef write_session_image(const fs::path& folder, const std::string& file,
                             const cv::Mat& image) {
  std::vector<FormatProblem> problems;
  if (auto why = io_detail::lexical_path_problem(file))
    problems.push_back({file, *why});
  if (!is_storable(image))
    problems.push_back({file, "expected a non-empty 8- or 16-bit greyscale image"});
  if (!problems.empty())
    throw FormatError(problems);
  const auto png = io_detail::encode_png(image);
  io_detail::write_folder_file(folder, file, png);
  return ImageRef{file, sha256_hex(png)};
}

std::string session_manifest_text(const SessionManifest& manifest) {
  std::vector<FormatProblem> problems;
  std::string text = checked_manifest_text(manifest, problems);
  if (io_detail::has_blocking_problem(problems, true))
    throw FormatError(problems);
  return text;
}

void write_session_manifest(const fs::path& folder, const SessionManifest& manifest) {
  write_file_atomically(folder / kSessionManifestFile, session_manifest_text(manifest));
}

SessionManifest write_session(const fs::path& folder, SessionManifest manifest,
                              const SessionImages& images) {
  SessionEncoder encoder(manifest);
  encoder.encode(images);
  std::vector<FormatProblem>& problems = encoder.problems();
  const std::string text = checked_manifest_text(manifest, problems);
  if (io_detail::has_blocking_problem(problems, true))
    throw FormatError(problems);
  fs::create_directories(folder);
  for (const auto& image : encoder.encoded())
    io_detail::write_folder_file(folder, image.file, image.png);
  write_file_atomically(folder / kSessionManifestFile, text);
  return manifest;
}

}  // namespace horizon::pipeline
