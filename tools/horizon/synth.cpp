// horizon synth: renders a complete session folder of a scene on the simulated
// bench, and its ground truth as a maps folder in DIR/ground-truth/.

#include <algorithm>
#include <chrono>
#include <ctime>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "horizon/config/load.hpp"
#include "horizon/drivers/sim_rig.hpp"
#include "horizon/pipeline/io/maps.hpp"
#include "horizon/pipeline/io/session.hpp"
#include "horizon/pipeline/io/sha256.hpp"
#include "horizon/sim/bench.hpp"
#include "horizon/sim/ground_truth.hpp"
#include "horizon/sim/session_render.hpp"

namespace horizon::cli {

namespace {

struct SynthOptions {
  std::string scene;  // empty: the rig's (small-objects by default)
  std::string out;
  std::string size;   // WxH; empty: the rig's
  std::string noise;  // none | realistic; empty: the rig's
  std::optional<std::uint64_t> seed;
  std::string config;
};

std::optional<cv::Size> parse_size(const std::string& text) {
  int width = 0;
  int height = 0;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> width >> x >> height) || x != 'x' || width < 16 || height < 16 || !in.eof()) {
    return std::nullopt;
  }
  return cv::Size(width, height);
}

std::string check_size(const std::string& text) {
  return parse_size(text) ? ""
                          : "expected WxH of at least 16x16, e.g. 1600x1200, got '" + text + "'";
}

std::string check_scene(const std::string& name) {
  const std::vector<std::string> presets = sim::preset_names();
  if (std::find(presets.begin(), presets.end(), name) != presets.end() ||
      std::filesystem::is_regular_file(name)) {
    return "";
  }
  std::string known;
  for (const std::string& preset : presets) {
    known += (known.empty() ? "" : ", ") + preset;
  }
  return "unknown scene preset '" + name + "' and no such file (presets: " + known + ")";
}

config::NoiseLevel noise_of(const std::string& text) {
  return text == "realistic" ? config::NoiseLevel::Realistic : config::NoiseLevel::None;
}

drivers::SimRig synth_rig(const config::RigConfig& rig, const SynthOptions& options) {
  drivers::SimRigOverrides overrides;
  if (!options.scene.empty()) {
    overrides.scene = options.scene;
  }
  if (!options.size.empty()) {
    overrides.size = parse_size(options.size);
  }
  if (!options.noise.empty()) {
    overrides.noise = noise_of(options.noise);
  }
  overrides.seed = options.seed;
  return drivers::sim_rig_from_config(rig, overrides);
}

void report_progress(const std::string& image, int index, int total) {
  std::cerr << "synth: [" << index << "/" << total << "] " << image << "\n";
}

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

pipeline::Response response_of(config::ResponseKind kind) {
  switch (kind) {
    case config::ResponseKind::Srgb:
      return pipeline::Response::Srgb;
    case config::ResponseKind::Gamma:
      return pipeline::Response::Gamma;
    case config::ResponseKind::Linear:
      break;
  }
  return pipeline::Response::Linear;
}

pipeline::SessionManifest manifest_of(const drivers::SimRig& rig,
                                      const config::CameraConfig& camera) {
  pipeline::SessionManifest manifest;
  const std::string& scene = rig.bench.scene.name;
  manifest.id = utc_now("%Y-%m-%dT%H%M%S") + "-" + scene;
  manifest.created = utc_now("%Y-%m-%dT%H:%M:%SZ");
  for (const sim::SimLamp& lamp : rig.bench.render.lamps) {
    manifest.lamps.push_back({lamp.name, lamp.position_mm});
  }
  manifest.camera = {{response_of(camera.response.kind), camera.response.gamma},
                     camera.black_level,
                     rig.exposure.exposure_us,
                     rig.exposure.gain};
  const sim::CheckerboardTarget& board = rig.bench.checkerboard;
  pipeline::CheckerboardGeometry geometry;
  geometry.inner_cols = board.inner_cols;
  geometry.inner_rows = board.inner_rows;
  geometry.square_mm = board.square_mm;
  manifest.geometry.checkerboard = geometry;
  manifest.extra["synth"] = {{"scene", scene}, {"seed", rig.camera.seed}};
  return manifest;
}

pipeline::Maps maps_of(const sim::GroundTruth& truth, const pipeline::SessionManifest& session,
                       const std::filesystem::path& session_folder) {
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
  maps.session_id = session.id;
  maps.session_sha256 = pipeline::sha256_file(session_folder / pipeline::kSessionManifestFile);
  maps.pipeline_version = "horizon-sim ground truth";
  maps.pipeline_parameters = {{"source", "exact, from the height field"}};
  return maps;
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

int run_synth(const SynthOptions& options) {
  const config::RigConfig config = options.config.empty() ? drivers::default_sim_rig_config()
                                                          : config::load_rig_config(options.config);
  const drivers::SimRig rig = synth_rig(config, options);
  if (!sim::scene_fits_view(rig.bench.scene, rig.bench.render.camera)) {
    std::cerr << "synth: warning: scene '" << rig.bench.scene.name
              << "' is larger than the camera's view; part of it will not be seen\n";
  }
  sim::SimBench bench(rig.bench);
  const sim::SyntheticSession session =
      sim::render_session(bench, rig.exposure, rig.camera.sensor, rig.camera.seed, report_progress);
  const std::filesystem::path out(options.out);
  const pipeline::SessionManifest written =
      pipeline::write_session(out, manifest_of(rig, config.camera), images_of(session));
  std::cerr << "synth: ground truth\n";
  const sim::GroundTruth truth = sim::ground_truth(*bench.renderer(sim::Target::Scene));
  pipeline::Maps maps = maps_of(truth, written, out);
  write_truth_extras(out / "ground-truth", truth, maps);
  pipeline::write_maps(out / "ground-truth", maps);
  std::cout << "session: " << out.string() << "\nground truth: " << (out / "ground-truth").string()
            << "\n";
  return kExitOk;
}

}  // namespace

void add_synth_command(CLI::App& app, Action& run) {
  auto options = std::make_shared<SynthOptions>();
  CLI::App* synth = app.add_subcommand(
      "synth", "render a session folder of a scene on the simulated bench, with its ground truth");
  synth
      ->add_option(
          "--scene", options->scene,
          "preset name or scene JSON file (docs/sim.md; default: the rig's, small-objects)")
      ->check(check_scene);
  synth->add_option("--out", options->out, "session folder to write")->required();
  synth->add_option("--size", options->size, "image size WxH (default: the rig's, 1600x1200)")
      ->check(check_size);
  synth->add_option("--noise", options->noise, "none or realistic (default: the rig's)")
      ->check(CLI::IsMember({"none", "realistic"}));
  synth->add_option("--seed", options->seed, "noise seed (default: the rig's)");
  synth->add_option("--config", options->config, "rig config (default: the standard sim rig)");
  synth->callback([options, &run] { run = [options] { return run_synth(*options); }; });
}

}  // namespace horizon::cli
