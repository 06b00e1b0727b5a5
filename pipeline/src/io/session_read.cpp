// Reading a session folder: the manifest, then every image it names.

#include <algorithm>
#include <fstream>
#include <sstream>

#include "horizon/pipeline/io/directions.hpp"
#include "horizon/pipeline/io/session.hpp"
#include "image_files.hpp"
#include "session_manifest.hpp"

namespace horizon::pipeline {
namespace {

namespace fs = std::filesystem;
using io_detail::ImageFileSpec;
using io_detail::PixelFormat;

struct LoadedSession {
  Session session;
  std::vector<FormatProblem> problems;
};

std::optional<std::string> read_manifest_text(const fs::path& folder,
                                              std::vector<FormatProblem>& problems) {
  const fs::path file = folder / kSessionManifestFile;
  std::error_code error;
  if (!fs::is_regular_file(file, error)) {
    const std::string where = fs::is_directory(folder, error)
                                  ? "no session.json in " + folder.string()
                                  : folder.string() + " is not a folder";
    problems.push_back({kSessionManifestFile, "missing: " + where});
    return std::nullopt;
  }
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) {
    problems.push_back({kSessionManifestFile, "cannot be read"});
    return std::nullopt;
  }
  return text.str();
}

// Reads every image of a session, then checks they share one size.
class ImageLoader {
 public:
  ImageLoader(const fs::path& folder, std::vector<FormatProblem>& problems)
      : folder_(folder), problems_(problems) {}

  cv::Mat load(const ImageRef& ref) {
    // An unusable checksum was already reported with the manifest; do not report a mismatch too.
    const auto sha256 = ref.sha256.empty() ? std::nullopt : std::optional<std::string>(ref.sha256);
    const ImageFileSpec spec{ref.file, sha256, kSessionManifestFile, PixelFormat::Grey8or16};
    auto image = io_detail::read_image_file(folder_, spec, problems_);
    if (!image)
      return {};
    sizes_.push_back({ref.file, image->size()});
    return *image;
  }

  // Names every image whose size differs from the most common one, so a
  // single odd image is blamed rather than all the others.
  void check_sizes() const {
    if (sizes_.empty())
      return;
    const auto& common = most_common_size();
    for (const auto& [file, size] : sizes_) {
      if (size != common.second)
        problems_.push_back({file, "the image is " + io_detail::size_text(size) + ", but " +
                                       common.first + " is " + io_detail::size_text(common.second) +
                                       " (all images of a session must be the same size)"});
    }
  }

 private:
  using FileSize = std::pair<std::string, cv::Size>;

  const FileSize& most_common_size() const {
    const FileSize* best = &sizes_.front();
    std::ptrdiff_t best_count = 0;
    for (const auto& entry : sizes_) {
      const auto count = std::count_if(sizes_.begin(), sizes_.end(), [&](const FileSize& other) {
        return other.second == entry.second;
      });
      if (count > best_count) {
        best = &entry;
        best_count = count;
      }
    }
    return *best;
  }

  const fs::path& folder_;
  std::vector<FormatProblem>& problems_;
  std::vector<FileSize> sizes_;
};

// The standard lamps first, in their standard order, then any other lamp in
// the manifest's order: the order decides which image a size mismatch is
// measured against, and keeps version 1's messages as they were.
std::vector<std::string> loading_order(const SessionManifest& manifest) {
  std::vector<std::string> order;
  for (const auto& direction : kStandardDirections)
    order.emplace_back(direction.name);
  for (const auto& lamp : manifest.lamps) {
    if (!standard_azimuth_deg(lamp.name))
      order.push_back(lamp.name);
  }
  return order;
}

void load_lamp_images(ImageLoader& loader, const std::vector<std::string>& order,
                      const std::map<std::string, ImageRef>& refs,
                      std::map<std::string, cv::Mat>& images) {
  for (const auto& lamp : order) {
    const auto ref = refs.find(lamp);
    if (ref == refs.end())
      continue;
    cv::Mat image = loader.load(ref->second);
    if (!image.empty())
      images[lamp] = image;
  }
}

void load_images(const SessionManifest& manifest, const fs::path& folder, SessionImages& images,
                 std::vector<FormatProblem>& problems) {
  ImageLoader loader(folder, problems);
  const auto order = loading_order(manifest);
  load_lamp_images(loader, order, manifest.white, images.white);
  load_lamp_images(loader, order, manifest.target, images.target);
  if (manifest.dark)
    images.dark = loader.load(*manifest.dark);
  if (const auto& board = manifest.geometry.checkerboard; board && !board->image.empty())
    images.checkerboard = loader.load({board->image, board->sha256});
  loader.check_sizes();
}

LoadedSession load_session(const fs::path& folder) {
  LoadedSession loaded;
  loaded.session.folder = folder;
  const auto text = read_manifest_text(folder, loaded.problems);
  if (!text)
    return loaded;
  // A manifest that cannot be parsed names no images, so this reads what it can.
  loaded.session.manifest = io_detail::manifest_from_text(*text, loaded.problems);
  load_images(loaded.session.manifest, folder, loaded.session.images, loaded.problems);
  return loaded;
}

}  // namespace

std::vector<FormatProblem> check_session(const fs::path& folder) {
  return load_session(folder).problems;
}

Session read_session(const fs::path& folder, ReadSessionOptions options) {
  LoadedSession loaded = load_session(folder);
  if (io_detail::has_blocking_problem(loaded.problems, options.allow_incomplete))
    throw FormatError(loaded.problems);
  return std::move(loaded.session);
}

}  // namespace horizon::pipeline
