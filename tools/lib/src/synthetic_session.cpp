#include "horizon/tools/synthetic_session.hpp"

#include <ctime>
#include <opencv2/imgcodecs.hpp>

#include "horizon/pipeline/io/sha256.hpp"
#include "horizon/rig/session_camera.hpp"
#include "horizon/sim/bench.hpp"

namespace horizon::tools {
namespace {

pipeline::SessionImages images_of(const sim::SyntheticSession& session) {
  pipeline::SessionImages images;
  images.white = session.white;
  images.target = session.target;
  images.dark = session.dark;
  images.checkerboard = session.checkerboard;
  return images;
}

std::string utc_now(const char* format) {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, format, &utc);
  return text;
}

// Beyond the maps format: the height and the true shadow masks per lamp.
void write_truth_extras(const std::filesystem::path& folder, const sim::GroundTruth& truth,
                        pipeline::Maps& maps) {
  std::filesystem::create_directories(folder / "shadows");
  cv::imwrite((folder / "height_mm.tiff").string(), truth.height_mm);
  nlohmann::json shadows = nlohmann::json::object();
  for (const sim::LampTruth& lamp : truth.lamps) {
    const std::string cast = "shadows/" + lamp.name + "-cast.png";
    const std::string attached = "shadows/" + lamp.name + "-attached.png";
    cv::imwrite((folder / cast).string(), lamp.cast);
    cv::imwrite((folder / attached).string(), lamp.attached);
    shadows[lamp.name] = {{"cast", cast}, {"attached", attached}};
  }
  maps.extra["ground_truth"] = {{"height_mm", "height_mm.tiff"}, {"shadows", shadows}};
}

}  // namespace

pipeline::SessionManifest synthetic_manifest(const drivers::SimRig& rig,
                                             const config::CameraConfig& camera) {
  pipeline::SessionManifest manifest;
  const std::string& scene = rig.bench.scene.name;
  manifest.id = utc_now("%Y-%m-%dT%H%M%S") + "-" + scene;
  manifest.created = utc_now("%Y-%m-%dT%H:%M:%SZ");
  for (const sim::SimLamp& lamp : rig.bench.render.lamps) {
    manifest.lamps.push_back({lamp.name, lamp.position_mm});
  }
  manifest.camera = rig::session_camera_of(camera, rig.exposure.exposure_us, rig.exposure.gain);
  const sim::CheckerboardTarget& board = rig.bench.checkerboard;
  pipeline::CheckerboardGeometry geometry;
  geometry.inner_cols = board.inner_cols;
  geometry.inner_rows = board.inner_rows;
  geometry.square_mm = board.square_mm;
  manifest.geometry.checkerboard = geometry;
  manifest.extra["synth"] = {{"scene", scene}, {"seed", rig.camera.seed}};
  return manifest;
}

SyntheticCapture synthesize(const drivers::SimRig& rig, const config::CameraConfig& camera,
                            const sim::SessionProgress& progress) {
  SyntheticCapture capture{rig, {}, {}, {}};
  sim::SimBench bench(rig.bench);
  const sim::SyntheticSession rendered =
      sim::render_session(bench, rig.exposure, rig.camera.sensor, rig.camera.seed, progress);
  capture.session.manifest = synthetic_manifest(rig, camera);
  capture.session.images = images_of(rendered);
  capture.renderer = bench.renderer(sim::Target::Scene);
  capture.truth = sim::ground_truth(*capture.renderer);
  return capture;
}

SyntheticCapture synthesize(const config::RigConfig& rig, const drivers::SimRigOverrides& overrides,
                            const sim::SessionProgress& progress) {
  return synthesize(drivers::sim_rig_from_config(rig, overrides), rig.camera, progress);
}

pipeline::Maps truth_maps(const sim::GroundTruth& truth, const std::string& session_id,
                          const std::string& session_sha256) {
  pipeline::Maps maps;
  maps.width = truth.width;
  maps.height = truth.height;
  maps.homography_px_to_mm = truth.homography_px_to_mm;
  for (const sim::TrueHorizon& horizon : truth.horizons) {
    pipeline::HorizonMap map;
    map.name = horizon.name;
    map.azimuth_deg = horizon.azimuth_deg;
    map.elevation_deg = horizon.elevation_deg;
    maps.directions.push_back(map);
  }
  maps.normals = truth.normals;
  maps.albedo = truth.albedo;
  maps.session_id = session_id;
  maps.session_sha256 = session_sha256;
  maps.pipeline_version = "horizon-sim ground truth";
  maps.pipeline_parameters = {{"source", "exact, from the height field"}};
  return maps;
}

void write_synthetic_capture(const std::filesystem::path& folder, SyntheticCapture& capture) {
  capture.session.manifest =
      pipeline::write_session(folder, capture.session.manifest, capture.session.images);
  capture.session.folder = folder;
  pipeline::Maps maps = truth_maps(capture.truth, capture.session.manifest.id,
                                   pipeline::sha256_file(folder / pipeline::kSessionManifestFile));
  write_truth_extras(folder / "ground-truth", capture.truth, maps);
  pipeline::write_maps(folder / "ground-truth", maps);
}

}  // namespace horizon::tools
