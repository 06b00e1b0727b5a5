// `horizon inspect` on a maps folder.

#include "commands.hpp"
#include "horizon/pipeline/io/maps.hpp"
#include "inspect.hpp"

namespace horizon::cli::inspect {
namespace {

using nlohmann::json;
using pipeline::Maps;

struct Statistics {
  double mean;
  double max;
};

Statistics statistics(const cv::Mat& values) {
  double max = 0;
  cv::minMaxLoc(values, nullptr, &max);
  return {cv::mean(values)[0], max};
}

json directions_json(const Maps& maps) {
  json list = json::array();
  for (const auto& map : maps.directions) {
    const Statistics stats = statistics(map.elevation_deg);
    list.push_back({{"name", map.name},
                    {"azimuth_deg", map.azimuth_deg},
                    {"file", map.file},
                    {"mean_elevation_deg", stats.mean},
                    {"max_elevation_deg", stats.max}});
  }
  return list;
}

json summary_json(const std::filesystem::path& folder, const Maps& maps) {
  const Statistics albedo = statistics(maps.albedo);
  return {
      {"folder", folder.string()},
      {"kind", "maps"},
      {"sound", true},
      {"width", maps.width},
      {"height", maps.height},
      {"directions", directions_json(maps)},
      {"normals", {{"file", maps.normals_file}}},
      {"albedo",
       {{"file", maps.albedo_file},
        {"albedo_scale", maps.albedo_scale},
        {"mean", albedo.mean},
        {"max", albedo.max}}},
      {"session", {{"id", maps.session_id}, {"sha256", maps.session_sha256}}},
      {"pipeline", {{"version", maps.pipeline_version}, {"parameters", maps.pipeline_parameters}}},
      {"problems", json::array()}};
}

void print_directions(std::ostream& out, const Maps& maps) {
  if (maps.directions.empty())
    print_field(out, "horizon", "none yet");
  std::string label = "horizon";
  for (const auto& map : maps.directions) {
    const Statistics stats = statistics(map.elevation_deg);
    print_field(out, label,
                map.name + " (" + fixed(map.azimuth_deg, 0) + " deg) " + map.file + ": mean " +
                    fixed(stats.mean, 2) + " deg, max " + fixed(stats.max, 2) + " deg");
    label = "";
  }
}

void print_summary(std::ostream& out, const std::filesystem::path& folder, const Maps& maps) {
  const Statistics albedo = statistics(maps.albedo);
  out << folder.string() << ": sound maps folder\n";
  print_field(out, "size", std::to_string(maps.width) + "x" + std::to_string(maps.height) + " px");
  print_field(
      out, "session",
      maps.session_id + " (session.json sha256 " + maps.session_sha256.substr(0, 12) + "...)");
  print_field(out, "pipeline",
              maps.pipeline_version + ", parameters " + maps.pipeline_parameters.dump());
  print_field(out, "geometry", "homography_px_to_mm " + matrix_text(maps.homography_px_to_mm));
  print_directions(out, maps);
  print_field(out, "normals", maps.normals_file);
  print_field(out, "albedo",
              maps.albedo_file + ": scale " + fixed(maps.albedo_scale, 2) + ", mean " +
                  fixed(albedo.mean, 3) + ", max " + fixed(albedo.max, 3));
}

}  // namespace

int inspect_maps(const std::filesystem::path& folder, const Output& output) {
  Maps maps;
  try {
    maps = pipeline::read_maps(folder);
  } catch (const pipeline::FormatError& error) {
    return report_problems(folder, "maps", error.problems(), output);
  }
  if (output.as_json)
    output.out << summary_json(folder, maps).dump(2) << "\n";
  else
    print_summary(output.out, folder, maps);
  return kExitOk;
}

}  // namespace horizon::cli::inspect
