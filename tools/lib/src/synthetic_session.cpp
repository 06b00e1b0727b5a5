#include "horizon/tools/synthetic_session.hpp"

#include <ctime>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "horizon/pipeline/io/sha256.hpp"
#include "horizon/rig/session_camera.hpp"
#include "horizon/sim/bench.hpp"
#include "horizon/sim/sensor.hpp"
#include "horizon/tools/evaluation.hpp"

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

namespace {

constexpr double kDomeLightDistanceMm = 400.0;

// The extra lights of add_dome_lights, in order.
std::vector<sim::SimLamp> dome_lights(int count) {
  struct Ring {
    double first_azimuth_deg;
    double elevation_deg;
  };
  constexpr Ring kRings[] = {{22.5, 25.0}, {22.5, 50.0}, {11.25, 38.0}};
  std::vector<sim::SimLamp> lights;
  for (const Ring& ring : kRings) {
    for (int k = 0; k < 8 && static_cast<int>(lights.size()) < count; ++k) {
      lights.push_back(far_lamp("", ring.first_azimuth_deg + 45.0 * k, ring.elevation_deg,
                                kDomeLightDistanceMm));
    }
  }
  return lights;
}

std::string dome_name(size_t index) {
  const std::string number = std::to_string(index + 1);
  return "L" + std::string(number.size() < 2 ? 1 : 0, '0') + number;
}

}  // namespace

void drop_white_reference(SyntheticCapture& capture) {
  pipeline::SessionManifest& manifest = capture.session.manifest;
  manifest.format = pipeline::kSessionFormatV2;
  manifest.white_reference = pipeline::WhiteReference::None;
  manifest.white.clear();
  capture.session.images.white.clear();
}

void add_dome_lights(SyntheticCapture& capture, int count) {
  if (count < 1 || count > 24)
    throw std::invalid_argument("add_dome_lights: from 1 to 24 more lights");
  pipeline::SessionManifest& manifest = capture.session.manifest;
  pipeline::SessionImages& images = capture.session.images;
  // The rig's eight, renamed.
  std::vector<pipeline::SessionLamp> lamps;
  std::map<std::string, cv::Mat> white, target;
  for (const pipeline::SessionLamp& lamp : manifest.lamps) {
    pipeline::SessionLamp renamed = lamp;
    renamed.name = dome_name(lamps.size());
    if (images.white.count(lamp.name) != 0)
      white[renamed.name] = images.white.at(lamp.name);
    target[renamed.name] = images.target.at(lamp.name);
    lamps.push_back(renamed);
  }
  // The others, rendered on the same scene and a white card, exposed alike.
  sim::SimBench bench(capture.rig.bench);
  const std::shared_ptr<const sim::Renderer> card = bench.renderer(sim::Target::WhiteReference);
  const std::vector<sim::SimLamp> lights = dome_lights(count);
  for (size_t i = 0; i < lights.size(); ++i) {
    const std::string name = dome_name(lamps.size());
    const std::uint64_t stream = 1000 + 2 * i;
    target[name] = sim::expose(capture.renderer->render(lights[i]), capture.rig.exposure,
                               capture.rig.camera.sensor, capture.rig.camera.seed, stream)
                       .image;
    white[name] = sim::expose(card->render(lights[i]), capture.rig.exposure,
                              capture.rig.camera.sensor, capture.rig.camera.seed, stream + 1)
                      .image;
    lamps.push_back({name, lights[i].position_mm, nlohmann::json::object()});
  }
  manifest.format = pipeline::kSessionFormatV2;
  manifest.lamps = lamps;
  manifest.white.clear();
  manifest.target.clear();
  for (const pipeline::SessionLamp& lamp : lamps) {
    manifest.target[lamp.name] = {"target/" + lamp.name + ".png", ""};
    if (manifest.white_reference == pipeline::WhiteReference::Images)
      manifest.white[lamp.name] = {"white/" + lamp.name + ".png", ""};
  }
  images.target = std::move(target);
  images.white = manifest.white_reference == pipeline::WhiteReference::Images
                     ? std::move(white)
                     : std::map<std::string, cv::Mat>{};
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
