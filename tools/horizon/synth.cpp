// horizon synth: renders a complete session folder of a scene on the simulated
// bench, and its ground truth as a maps folder in DIR/ground-truth/.

#include <iostream>

#include "commands.hpp"
#include "horizon/tools/synthetic_session.hpp"
#include "sim_options.hpp"

namespace horizon::cli {

namespace {

struct SynthOptions {
  SimRigOptions rig;
  std::string out;
};

void report_progress(const std::string& image, int index, int total) {
  std::cerr << "synth: [" << index << "/" << total << "] " << image << "\n";
}

int run_synth(const SynthOptions& options) {
  const config::RigConfig config = sim_rig_config(options.rig);
  const drivers::SimRig rig = sim_rig_of(config, options.rig);
  warn_if_scene_too_large(rig, "synth");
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
  synth->add_option("--out", options->out, "session folder to write")->required();
  add_sim_rig_options(*synth, options->rig);
  synth->callback([options, &run] { run = [options] { return run_synth(*options); }; });
}

}  // namespace horizon::cli
