// `horizon inspect` on a session folder.

#include <cmath>
#include <iomanip>
#include <map>
#include <numbers>
#include <sstream>

#include "commands.hpp"
#include "horizon/pipeline/io/session.hpp"
#include "inspect.hpp"

namespace horizon::cli::inspect {
namespace {

using nlohmann::json;
using pipeline::FormatProblem;
using pipeline::Session;

constexpr double kDegrees = 180.0 / std::numbers::pi;

struct LampPlacement {
  double azimuth_deg;    // compass bearing from the origin
  double elevation_deg;  // above the target plane
  double distance_mm;    // from the origin
};

LampPlacement placement(const cv::Vec3d& position) {
  const double across = std::hypot(position[0], position[1]);
  // Compass bearing: N (+y) = 0, E (+x) = 90.
  const double azimuth = std::fmod(std::atan2(position[0], position[1]) * kDegrees + 360.0, 360.0);
  return {azimuth, std::atan2(position[2], across) * kDegrees, cv::norm(position)};
}

std::string response_text(const pipeline::CameraResponse& response) {
  switch (response.kind) {
    case pipeline::Response::Linear:
      return "linear";
    case pipeline::Response::Srgb:
      return "srgb";
    case pipeline::Response::Gamma:
      return "gamma " + fixed(response.gamma, 2);
  }
  return "";
}

std::vector<const cv::Mat*> all_images(const pipeline::SessionImages& images) {
  std::vector<const cv::Mat*> list;
  for (const auto& [lamp, image] : images.white)
    list.push_back(&image);
  for (const auto& [lamp, image] : images.target)
    list.push_back(&image);
  for (const cv::Mat* image : {&images.dark, &images.checkerboard}) {
    if (!image->empty())
      list.push_back(image);
  }
  return list;
}

// Number of images per bit depth, e.g. {16: 17, 8: 1}.
std::map<int, int> bit_depths(const pipeline::SessionImages& images) {
  std::map<int, int> depths;
  for (const cv::Mat* image : all_images(images))
    ++depths[image->depth() == CV_16U ? 16 : 8];
  return depths;
}

cv::Size image_size(const pipeline::SessionImages& images) {
  const auto list = all_images(images);
  return list.empty() ? cv::Size() : list.front()->size();
}

json lamps_json(const pipeline::SessionManifest& manifest) {
  json lamps = json::array();
  for (const auto& lamp : manifest.lamps) {
    const LampPlacement where = placement(lamp.position_mm);
    lamps.push_back(
        {{"name", lamp.name},
         {"position_mm", {lamp.position_mm[0], lamp.position_mm[1], lamp.position_mm[2]}},
         {"azimuth_deg", where.azimuth_deg},
         {"elevation_deg", where.elevation_deg},
         {"distance_mm", where.distance_mm}});
  }
  return lamps;
}

json geometry_json(const pipeline::SessionGeometry& geometry) {
  json block = json::object();
  if (const auto& board = geometry.checkerboard)
    block["checkerboard"] = {{"image", board->image},
                             {"inner_corners", {board->inner_cols, board->inner_rows}},
                             {"square_mm", board->square_mm}};
  if (geometry.homography_px_to_mm) {
    const auto& h = *geometry.homography_px_to_mm;
    block["homography_px_to_mm"] = {
        {h(0, 0), h(0, 1), h(0, 2)}, {h(1, 0), h(1, 1), h(1, 2)}, {h(2, 0), h(2, 1), h(2, 2)}};
  }
  block["uses"] = geometry.homography_px_to_mm ? "homography_px_to_mm" : "checkerboard";
  return block;
}

json summary_json(const Session& session, const std::vector<FormatProblem>& incomplete) {
  const auto& manifest = session.manifest;
  const cv::Size size = image_size(session.images);
  json depths = json::object();
  for (const auto& [bits, count] : bit_depths(session.images))
    depths[std::to_string(bits)] = count;
  return {{"folder", session.folder.string()},
          {"kind", "session"},
          {"sound", true},
          {"complete", incomplete.empty()},
          {"id", manifest.id},
          {"state", manifest.state},
          {"created", manifest.created},
          {"image", {{"width", size.width}, {"height", size.height}, {"bit_depths", depths}}},
          {"lamps", lamps_json(manifest)},
          {"camera", pipeline::session_manifest_to_json(manifest)["camera"]},
          {"geometry", geometry_json(manifest.geometry)},
          {"dark_frame", manifest.dark.has_value()},
          {"problems", problems_json(incomplete)}};
}

std::string images_text(const pipeline::SessionImages& images) {
  const cv::Size size = image_size(images);
  std::string text =
      std::to_string(size.width) + "x" + std::to_string(size.height) + " px greyscale";
  const auto depths = bit_depths(images);
  for (auto depth = depths.rbegin(); depth != depths.rend(); ++depth)
    text += ", " + std::to_string(depth->first) + "-bit (" + std::to_string(depth->second) +
            (depth->second == 1 ? " file)" : " files)");
  return text;
}

void print_lamps(std::ostream& out, const pipeline::SessionManifest& manifest) {
  out << "lamps     name      x mm      y mm      z mm   azimuth  elevation  distance mm\n";
  for (const auto& lamp : manifest.lamps) {
    const LampPlacement where = placement(lamp.position_mm);
    std::ostringstream line;
    line << "          " << std::left << std::setw(4) << lamp.name << std::right;
    for (int axis = 0; axis < 3; ++axis)
      line << std::setw(10) << fixed(lamp.position_mm[axis], 1);
    line << std::setw(10) << fixed(where.azimuth_deg, 1) << std::setw(11)
         << fixed(where.elevation_deg, 1) << std::setw(13) << fixed(where.distance_mm, 1);
    out << line.str() << "\n";
  }
}

void print_geometry(std::ostream& out, const pipeline::SessionGeometry& geometry) {
  std::string label = "geometry";
  if (const auto& board = geometry.checkerboard) {
    print_field(out, label,
                "checkerboard " + board->image + ": " + std::to_string(board->inner_cols) + "x" +
                    std::to_string(board->inner_rows) + " inner corners, " +
                    fixed(board->square_mm, 2) + " mm squares" +
                    (geometry.homography_px_to_mm ? " (not used: a homography is given)" : ""));
    label = "";
  }
  if (geometry.homography_px_to_mm)
    print_field(out, label, "homography_px_to_mm " + matrix_text(*geometry.homography_px_to_mm));
}

void print_summary(std::ostream& out, const Session& session,
                   const std::vector<FormatProblem>& incomplete) {
  const auto& manifest = session.manifest;
  const auto& camera = manifest.camera;
  out << session.folder.string() << ": sound session folder"
      << (incomplete.empty() ? "" : ", but incomplete: it cannot be processed yet") << "\n";
  print_field(out, "id", manifest.id);
  print_field(out, "state", manifest.state);
  print_field(out, "created", manifest.created);
  print_field(out, "images", images_text(session.images));
  print_field(out, "dark", manifest.dark ? "yes (" + manifest.dark->file + ")" : "no");
  // A version-2 session (an import) may not know its exposure or gain (0).
  const std::string exposure =
      camera.exposure_us > 0 ? fixed(camera.exposure_us, 0) + " us" : std::string("unknown");
  const std::string gain = camera.gain > 0 ? fixed(camera.gain, 2) : std::string("unknown");
  print_field(out, "camera",
              "response " + response_text(camera.response) + ", black level " +
                  fixed(camera.black_level, 4) + ", exposure " + exposure + ", gain " + gain);
  if (manifest.format != pipeline::kSessionFormat)
    print_field(
        out, "format",
        manifest.format + ", white reference " +
            (manifest.white_reference == pipeline::WhiteReference::Images ? "images" : "none"));
  print_geometry(out, manifest.geometry);
  print_lamps(out, manifest);
  for (const auto& problem : incomplete)
    print_field(out, "missing", problem.message);
}

}  // namespace

int inspect_session(const std::filesystem::path& folder, const Output& output) {
  const auto problems = pipeline::check_session(folder);
  std::vector<FormatProblem> incomplete;
  for (const auto& problem : problems) {
    if (problem.kind != FormatProblem::Kind::Incomplete)
      return report_problems(folder, "session", problems, output);
    incomplete.push_back(problem);
  }
  const Session session = pipeline::read_session(folder, {.allow_incomplete = true});
  if (output.as_json)
    output.out << summary_json(session, incomplete).dump(2) << "\n";
  else
    print_summary(output.out, session, incomplete);
  return incomplete.empty() ? kExitOk : kExitFailure;
}

}  // namespace horizon::cli::inspect
