#include "sim_options.hpp"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <vector>

#include "horizon/config/load.hpp"
#include "horizon/sim/bench.hpp"
#include "sim_rigs.hpp"

namespace horizon::cli {
namespace {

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

drivers::SimRigOverrides overrides_of(const SimRigOptions& options) {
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
  return overrides;
}

}  // namespace

void add_sim_rig_options(CLI::App& command, SimRigOptions& options,
                         const std::string& noise_default) {
  command
      .add_option("--scene", options.scene,
                  "preset name or scene JSON file (docs/sim.md; default: the rig's, small-objects)")
      ->check(check_scene);
  command.add_option("--size", options.size, "image size WxH (default: the rig's, 1600x1200)")
      ->check(check_size);
  command
      .add_option("--noise", options.noise, "none or realistic (default: " + noise_default + ")")
      ->check(CLI::IsMember({"none", "realistic"}));
  command.add_option("--seed", options.seed, "noise seed (default: the rig's)");
  CLI::Option* config =
      command.add_option("--config", options.config, "rig config (default: the standard sim rig)");
  command
      .add_option("--rig", options.rig,
                  "built-in sim rig: standard, or dome (config/rig.sim-dome.json: unequal lamps, "
                  "tilted camera, reflector beams, JPEG)")
      ->check(CLI::IsMember({"standard", "dome"}))
      ->excludes(config);
}

config::RigConfig sim_rig_config(const SimRigOptions& options) {
  if (options.rig == "dome") {
    return config::parse_rig_config(kSimDomeRigJson, "the built-in dome rig");
  }
  return options.config.empty() ? drivers::default_sim_rig_config()
                                : config::load_rig_config(options.config);
}

drivers::SimRig sim_rig_of(const config::RigConfig& config, const SimRigOptions& options) {
  return drivers::sim_rig_from_config(config, overrides_of(options));
}

void warn_if_scene_too_large(const drivers::SimRig& rig, const char* command) {
  if (!sim::scene_fits_view(rig.bench.scene, rig.bench.render.camera)) {
    std::cerr << command << ": warning: scene '" << rig.bench.scene.name
              << "' is larger than the camera's view; part of it will not be seen\n";
  }
}

}  // namespace horizon::cli
