// horizon synth: renders a complete session folder of a scene on the simulated
// bench, and its ground truth as a maps folder in DIR/ground-truth/.

#include <algorithm>
#include <iostream>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "horizon/config/load.hpp"
#include "horizon/drivers/sim_rig.hpp"
#include "horizon/sim/bench.hpp"
#include "horizon/tools/synthetic_session.hpp"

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

drivers::SimRigOverrides overrides_of(const SynthOptions& options) {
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

void report_progress(const std::string& image, int index, int total) {
  std::cerr << "synth: [" << index << "/" << total << "] " << image << "\n";
}

int run_synth(const SynthOptions& options) {
  const config::RigConfig config = options.config.empty() ? drivers::default_sim_rig_config()
                                                          : config::load_rig_config(options.config);
  const drivers::SimRig rig = drivers::sim_rig_from_config(config, overrides_of(options));
  if (!sim::scene_fits_view(rig.bench.scene, rig.bench.render.camera)) {
    std::cerr << "synth: warning: scene '" << rig.bench.scene.name
              << "' is larger than the camera's view; part of it will not be seen\n";
  }
  tools::SyntheticCapture capture = tools::synthesize(rig, config.camera, report_progress);
  std::cerr << "synth: writing\n";
  const std::filesystem::path out(options.out);
  tools::write_synthetic_capture(out, capture);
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
