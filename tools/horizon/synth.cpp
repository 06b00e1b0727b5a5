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
#include "horizon/pipeline/io/maps.hpp"
#include "horizon/pipeline/io/session.hpp"
#include "horizon/pipeline/io/sha256.hpp"
#include "horizon/sim/bench.hpp"
#include "horizon/sim/ground_truth.hpp"
#include "horizon/sim/session_render.hpp"

namespace horizon::cli {

namespace {

struct SynthOptions {
  std::string scene = "small-objects";
  std::string out;
  std::string size;   // WxH; empty: the rig's
  std::string noise;  // none | realistic; empty: the rig's
  std::optional<std::uint64_t> seed;
  std::string config;
};

// Everything the session needs besides the images.
struct SynthRig {
  sim::BenchParams bench;
  sim::SensorParams sensor;
  sim::Exposure exposure;
  std::uint64_t seed = 1;
  config::Response response;
  double black_level = 0.0;
};

// The bulbs of a rig differ the same way whatever the noise seed.
constexpr std::uint64_t kImbalanceSeed = 7;

config::RigConfig default_rig() {
  config::RigConfig rig;
  rig.name = "synth";
  const std::vector<sim::SimLamp> lamps = sim::standard_lamps();
  for (std::size_t i = 0; i < lamps.size(); ++i) {
    const cv::Vec3d p = lamps[i].position_mm;
    rig.lamps.push_back({lamps[i].name, {p[0], p[1], p[2]}, static_cast<int>(i)});
  }
  rig.camera.backend = "sim";
  rig.camera.params = config::SimCamera{};
  return rig;
}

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

sim::SensorParams sensor_of(const config::CameraConfig& camera, const config::SimCamera& sim,
                            bool realistic) {
  sim::SensorParams sensor =
      sim::sensor_preset(realistic ? sim::NoisePreset::Realistic : sim::NoisePreset::None);
  sensor.bit_depth = realistic ? sim.bit_depth : 16;
  sensor.black_level = camera.black_level;
  sensor.gamma = camera.response.gamma;
  sensor.response = camera.response.kind == config::ResponseKind::Srgb ? sim::ResponseCurve::Srgb
                    : camera.response.kind == config::ResponseKind::Gamma
                        ? sim::ResponseCurve::Gamma
                        : sim::ResponseCurve::Linear;
  return sensor;
}

std::vector<sim::SimLamp> lamps_of(const config::RigConfig& rig) {
  std::vector<sim::SimLamp> lamps;
  for (const config::Lamp& lamp : rig.lamps) {
    const auto& p = lamp.position_mm;
    lamps.push_back({lamp.name, {p[0], p[1], p[2]}, 1.0});
  }
  return lamps;
}

// A noise-free bench is an ideal one: balanced bulbs, no stray light.
SynthRig synth_rig(const config::RigConfig& rig, const SynthOptions& options) {
  if (rig.camera.backend != "sim") {
    throw CLI::ValidationError("--config", "the rig's camera is not the sim backend");
  }
  config::SimCamera sim = std::get<config::SimCamera>(rig.camera.params);
  const bool realistic = options.noise.empty() ? sim.noise == config::NoiseLevel::Realistic
                                               : options.noise == "realistic";
  SynthRig out;
  out.bench.render.camera = {sim.width, sim.height, sim.camera_height_mm, sim.fov_deg};
  if (!options.size.empty()) {
    const cv::Size size = *parse_size(options.size);
    out.bench.render.camera = sim::with_size(out.bench.render.camera, size.width, size.height);
  }
  out.bench.render.lamps =
      sim::with_imbalance(lamps_of(rig), realistic ? sim.lamp_imbalance : 0.0, kImbalanceSeed);
  out.bench.render.optics.stray_light = realistic ? sim.stray_light : 0.0;
  out.bench.scene = sim::load_scene(options.scene);
  out.sensor = sensor_of(rig.camera, sim, realistic);
  out.exposure = {rig.camera.exposure_us, rig.camera.gain};
  out.seed = options.seed.value_or(sim.seed);
  out.response = rig.camera.response;
  out.black_level = rig.camera.black_level;
  return out;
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

pipeline::SessionManifest manifest_of(const SynthRig& rig, const std::string& scene) {
  pipeline::SessionManifest manifest;
  manifest.id = utc_now("%Y-%m-%dT%H%M%S") + "-" + scene;
  manifest.created = utc_now("%Y-%m-%dT%H:%M:%SZ");
  for (const sim::SimLamp& lamp : rig.bench.render.lamps) {
    manifest.lamps.push_back({lamp.name, lamp.position_mm});
  }
  const auto kind = rig.response.kind == config::ResponseKind::Srgb    ? pipeline::Response::Srgb
                    : rig.response.kind == config::ResponseKind::Gamma ? pipeline::Response::Gamma
                                                                       : pipeline::Response::Linear;
  manifest.camera = {
      {kind, rig.response.gamma}, rig.black_level, rig.exposure.exposure_us, rig.exposure.gain};
  const sim::CheckerboardTarget& board = rig.bench.checkerboard;
  pipeline::CheckerboardGeometry geometry;
  geometry.inner_cols = board.inner_cols;
  geometry.inner_rows = board.inner_rows;
  geometry.square_mm = board.square_mm;
  manifest.geometry.checkerboard = geometry;
  manifest.extra["synth"] = {{"scene", scene}, {"seed", rig.seed}};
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
  const config::RigConfig rig_config =
      options.config.empty() ? default_rig() : config::load_rig_config(options.config);
  const SynthRig rig = synth_rig(rig_config, options);
  sim::SimBench bench(rig.bench);
  const sim::SyntheticSession session =
      sim::render_session(bench, rig.exposure, rig.sensor, rig.seed, report_progress);
  const std::filesystem::path out(options.out);
  const pipeline::SessionManifest written =
      pipeline::write_session(out, manifest_of(rig, options.scene), images_of(session));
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
  synth->add_option("--scene", options->scene, "preset name or scene JSON file (docs/sim.md)")
      ->capture_default_str()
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
