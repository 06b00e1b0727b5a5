// `horizon import`: lights read and picked, images matched, converted and
// written into a hidden folder beside the session, which is renamed into
// place last.

#include <cmath>
#include <ctime>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>
#include <system_error>

#include "horizon/pipeline/io/import.hpp"
#include "horizon/pipeline/io/luminance.hpp"
#include "horizon/pipeline/io/sha256.hpp"
#include "import_match.hpp"
#include "json_fields.hpp"

namespace horizon::pipeline {
namespace {

namespace fs = std::filesystem;
using io_detail::json;

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

std::string size_text(const cv::Size& size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height) + " px";
}

// The lights the session will have, in its lamp order, with their names.
struct ChosenLight {
  std::string name;
  std::size_t index;  // into the light file
  std::optional<CompassPick> pick;
};

std::vector<ChosenLight> choose_lights(const LightFile& lights, ImportPick pick) {
  std::vector<ChosenLight> chosen;
  if (pick == ImportPick::Compass) {
    std::vector<cv::Vec3d> values;
    for (const auto& light : lights.lights)
      values.push_back(light.value);
    try {
      for (const CompassPick& p : pick_compass(values))
        chosen.push_back({p.direction, p.light, p});
    } catch (const std::invalid_argument& error) {
      throw ImportError(std::string(error.what()) + " (use --pick all)");
    }
    return chosen;
  }
  if (lights.lights.size() < 3)
    throw ImportError("a session needs at least 3 lights, the light file has " +
                      std::to_string(lights.lights.size()));
  // L01, L02, ...: names that sort in the light file's order.
  const int width = std::max(2, static_cast<int>(std::to_string(lights.lights.size()).size()));
  for (std::size_t i = 0; i < lights.lights.size(); ++i) {
    std::ostringstream name;
    name << "L" << std::setw(width) << std::setfill('0') << i + 1;
    chosen.push_back({name.str(), i, std::nullopt});
  }
  return chosen;
}

// Reads the images and checks what every image of an import must share.
class ImageReader {
 public:
  explicit ImageReader(std::optional<CameraResponse> response) : response_(response) {}

  // `same_depth`: a checkerboard may be 8-bit beside 16-bit captures; only
  // its corners are used, so the captures' response serves it.
  cv::Mat read(const fs::path& file, bool same_depth = true) {
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
    if (image.empty())
      throw ImportError(file.string() + ": cannot be read as a JPEG, PNG or TIFF image");
    if (image.depth() != CV_8U && image.depth() != CV_16U)
      throw ImportError(file.string() + ": the image's samples are neither 8 nor 16 bit");
    check_size(file, image.size());
    if (same_depth)
      check_depth(file, image.depth());
    try {
      return session_luminance(image, response());
    } catch (const std::invalid_argument& error) {
      throw ImportError(file.string() + ": " + error.what());
    }
  }

  // The first image read decides, unless --response did.
  CameraResponse response() const { return response_ ? *response_ : default_response(depth_); }
  std::string response_from() const {
    if (response_)
      return "--response";
    return depth_ == CV_8U ? "default for 8-bit images" : "default for 16-bit images";
  }
  cv::Size size() const { return size_; }

 private:
  void check_size(const fs::path& file, const cv::Size& size) {
    if (first_.empty()) {
      first_ = file.string();
      size_ = size;
    } else if (size != size_) {
      throw ImportError(file.string() + ": the image is " + size_text(size) + ", but " + first_ +
                        " is " + size_text(size_) +
                        " (all images of a session must be the same "
                        "size)");
    }
  }

  // Without --response the default depends on the depth, so a mix of depths
  // would mix responses in one session.
  void check_depth(const fs::path& file, int depth) {
    if (depth_ < 0) {
      depth_ = depth;
      depth_file_ = file.string();
    } else if (!response_ && depth != depth_) {
      throw ImportError(file.string() + ": the image is " + (depth == CV_8U ? "8" : "16") +
                        "-bit, but " + depth_file_ + " is " + (depth_ == CV_8U ? "8" : "16") +
                        "-bit; name the camera response with --response");
    }
  }

  std::optional<CameraResponse> response_;
  std::string first_;
  cv::Size size_;
  int depth_ = -1;
  std::string depth_file_;
};

// Pixel (col, row) to mm: origin at the image centre, y up.
cv::Matx33d scale_homography(double mm_per_px, const cv::Size& size) {
  const double cx = (size.width - 1) / 2.0;
  const double cy = (size.height - 1) / 2.0;
  return {mm_per_px, 0.0, -mm_per_px * cx, 0.0, -mm_per_px, mm_per_px * cy, 0.0, 0.0, 1.0};
}

fs::path staging_folder(const fs::path& out) {
  std::random_device random;
  std::ostringstream suffix;
  suffix << std::hex << random() << random();
  return fs::absolute(out).parent_path() /
         ("." + out.filename().string() + ".import-" + suffix.str());
}

class Importer {
 public:
  Importer(const ImportRequest& request, const fs::path& staging)
      : request_(request), staging_(staging), reader_(request.response) {}

  ImportReport run();

 private:
  void add_lamp(const ChosenLight& chosen);
  void add_geometry();
  json provenance() const;

  const ImportRequest& request_;
  fs::path staging_;
  ImageReader reader_;
  LightFile lights_;
  io_detail::ImageMatch targets_;
  std::optional<io_detail::ImageMatch> whites_;
  ImportReport report_;
};

ImportReport Importer::run() {
  lights_ = read_light_file(request_.light_file);
  const std::string label = request_.light_file.filename().string();
  const auto chosen = choose_lights(lights_, request_.pick);
  targets_ = io_detail::match_images(lights_, request_.images_dir, label);
  if (request_.white_dir)
    whites_ = io_detail::match_images(lights_, *request_.white_dir, label);
  report_.matched_by = targets_.matched_by;
  SessionManifest& manifest = report_.manifest;
  manifest.format = kSessionFormatV2;
  manifest.id = request_.out.filename().string();
  manifest.created = request_.created.empty() ? utc_now() : request_.created;
  manifest.white_reference = whites_ ? WhiteReference::Images : WhiteReference::None;
  fs::create_directories(staging_);
  for (const ChosenLight& light : chosen)
    add_lamp(light);
  add_geometry();
  // An imported capture does not say its exposure or gain (0: unknown), and
  // its black level is taken as 0: a dome's images come already developed.
  manifest.camera = {reader_.response(), 0.0, 0.0, 0.0};
  manifest.extra["import"] = provenance();
  if (lights_.dome_diameter_mm && lights_.kind == LightKind::Directions &&
      request_.distance_mm == kDirectionalDistanceMm) {
    std::ostringstream hint;
    hint << "the .dome gives a diameter of " << *lights_.dome_diameter_mm
         << " mm; its directions were placed at 1e6 mm (directional). Pass --distance-mm "
         << *lights_.dome_diameter_mm / 2 << " to place them on the dome instead";
    report_.warnings.push_back(hint.str());
  }
  write_session_manifest(staging_, manifest);
  return report_;
}

void Importer::add_lamp(const ChosenLight& chosen) {
  const LightEntry& light = lights_.lights[chosen.index];
  const fs::path& source = targets_.files[chosen.index];
  const cv::Vec3d position = lights_.kind == LightKind::Directions
                                 ? cv::Vec3d(light.value * request_.distance_mm)
                                 : light.value;
  SessionLamp lamp{chosen.name, position, json::object()};
  lamp.extra["source_file"] = source.filename().string();
  lamp.extra["light"] = light.where;
  SessionManifest& manifest = report_.manifest;
  manifest.target[chosen.name] =
      write_session_image(staging_, default_target_file(chosen.name), reader_.read(source));
  if (whites_) {
    const fs::path& white = whites_->files[chosen.index];
    lamp.extra["white_source_file"] = white.filename().string();
    manifest.white[chosen.name] =
        write_session_image(staging_, default_white_file(chosen.name), reader_.read(white));
  }
  manifest.lamps.push_back(lamp);
  report_.lamps.push_back(
      {chosen.name, source.filename().string(), light_angles(position), position, chosen.pick});
  if (chosen.pick && chosen.pick->off_deg > kCompassWarnDeg) {
    std::ostringstream warning;
    warning << std::fixed << std::setprecision(1) << chosen.name << ": the nearest light ("
            << source.filename().string() << ") is at azimuth " << chosen.pick->angles.azimuth_deg
            << ", " << chosen.pick->off_deg << " degrees from " << chosen.name << "'s "
            << chosen.pick->direction_azimuth_deg;
    report_.warnings.push_back(warning.str());
  }
}

void Importer::add_geometry() {
  SessionGeometry& geometry = report_.manifest.geometry;
  if (request_.mm_per_px)
    geometry.homography_px_to_mm = scale_homography(*request_.mm_per_px, reader_.size());
  if (const auto& board = request_.checkerboard) {
    const cv::Mat image = reader_.read(board->image, false);
    if (request_.check_checkerboard)
      request_.check_checkerboard(image, *board);
    const ImageRef ref = write_session_image(staging_, kDefaultCheckerboardFile, image);
    geometry.checkerboard = CheckerboardGeometry{ref.file, board->inner_cols, board->inner_rows,
                                                 board->square_mm, ref.sha256};
  }
}

json Importer::provenance() const {
  json block{{"source_folder", fs::absolute(request_.images_dir).lexically_normal().string()},
             {"light_file", fs::absolute(request_.light_file).lexically_normal().string()},
             {"light_file_sha256", sha256_file(request_.light_file)},
             {"light_file_format", lights_.format},
             {"light_count", lights_.lights.size()},
             {"matched_by", targets_.matched_by},
             {"pick", request_.pick == ImportPick::Compass ? "compass" : "all"},
             {"response_from", reader_.response_from()}};
  if (lights_.kind == LightKind::Directions)
    block["distance_mm"] = request_.distance_mm;
  if (request_.white_dir)
    block["white_folder"] = fs::absolute(*request_.white_dir).lexically_normal().string();
  return block;
}

}  // namespace

ImportReport import_capture(const ImportRequest& request) {
  if (fs::exists(request.out))
    throw ImportError(request.out.string() + ": already exists; an import writes a new session");
  if (!(request.distance_mm > 0) || !std::isfinite(request.distance_mm))
    throw ImportError("--distance-mm must be a positive number of mm");
  if (request.mm_per_px.has_value() == request.checkerboard.has_value())
    throw ImportError("give the geometry either as --mm-per-px or as --checkerboard");
  const fs::path staging = staging_folder(request.out);
  try {
    ImportReport report = Importer(request, staging).run();
    fs::rename(staging, request.out);
    return report;
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    throw;
  }
}

}  // namespace horizon::pipeline
