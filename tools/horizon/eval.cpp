// `horizon eval --scene NAME --report OUT.json`: synth -> process -> compare in
// memory. Prints the cast-shadow table (docs/quality.md, "horizon eval") and
// writes every figure to the report.

#include <chrono>
#include <filesystem>
#include <iostream>
#include <string>

#include "commands.hpp"
#include "horizon/pipeline/io/atomic_file.hpp"
#include "horizon/tools/evaluation.hpp"
#include "output_path.hpp"
#include "pipeline_options.hpp"
#include "progress.hpp"
#include "sim_options.hpp"

namespace horizon::cli {
namespace {

namespace fs = std::filesystem;

struct EvalOptions {
  SimRigOptions rig;
  fs::path report;
  bool force = false;
  bool no_white = false;
  int dome_lights = 0;
  bool drop_highlights = false;
  std::string horizon_method = "height_field";
};

int run_eval(EvalOptions options) {
  if (!may_write_output("eval", options.report, "--report", options.force))
    return kExitFailure;
  if (options.rig.noise.empty()) {
    options.rig.noise = "realistic";
  }
  const config::RigConfig config = sim_rig_config(options.rig);
  const drivers::SimRig rig = sim_rig_of(config, options.rig);
  warn_if_scene_too_large(rig, "eval");

  const auto start = std::chrono::steady_clock::now();
  ProgressBar synth_bar("eval: synth " + rig.bench.scene.name);
  tools::SyntheticCapture capture =
      tools::synthesize(rig, config.camera, [&](const std::string& image, int index, int total) {
        synth_bar.update(image, static_cast<double>(index) / total);
      });
  synth_bar.finish();
  const double synth_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (options.dome_lights > 0) {
    synth_bar.update("dome lights", 1.0);
    tools::add_dome_lights(capture, options.dome_lights);
  }
  if (options.no_white)
    tools::drop_white_reference(capture);
  tools::EvaluationOptions evaluation_options;
  evaluation_options.params.normals.drop_highlights = options.drop_highlights;
  evaluation_options.params.horizon.method = horizon_method(options.horizon_method);
  evaluation_options.noise = options.rig.noise;
  ProgressBar bar("eval: " + rig.bench.scene.name);
  tools::Evaluation evaluation = tools::evaluate(
      capture, evaluation_options,
      [&](std::string_view stage, double fraction) { bar.update(stage, fraction); });
  bar.finish();
  evaluation.evaluation_timings.insert(evaluation.evaluation_timings.begin(), {"synth", synth_s});

  std::cout << tools::format_table(evaluation) << std::flush;
  nlohmann::json report = tools::to_json(evaluation);
  if (options.dome_lights > 0) {
    synth_bar.update("dome lights", 1.0);
    tools::add_dome_lights(capture, options.dome_lights);
  }
  if (options.dome_lights > 0) {
    std::cout << "dome: " << options.dome_lights
              << " more lights beyond the eight, every one processed\n";
    report["dome_lights"] = options.dome_lights;
  }
  if (options.no_white) {
    std::cout << "no white reference: each lamp's field was estimated from the targets\n";
    report["white_reference"] = "none";
  }
  pipeline::write_file_atomically(options.report, report.dump(2) + "\n");
  std::cout << "report written to " << options.report.string() << "\n";
  return kExitOk;
}

}  // namespace

void add_eval_command(CLI::App& app, Action& run) {
  auto options = std::make_shared<EvalOptions>();
  CLI::App* command = app.add_subcommand(
      "eval",
      "measure how well the captured horizon maps predict cast shadows on the simulated bench "
      "(synth, process and compare in memory)");
  add_sim_rig_options(*command, options->rig, "realistic");
  command->add_option("--report", options->report, "JSON report to write (must not exist)")
      ->required();
  command->add_flag("--force", options->force, "replace --report if it exists");
  command
      ->add_option("--dome-lights", options->dome_lights,
                   "capture this many more lights, as a dome does, and process every one, "
                   "the lamps renamed L01, L02, ... as an import with --pick all names them")
      ->check(CLI::Range(0, 24));
  command->add_flag(
      "--drop-highlights", options->drop_highlights,
      "leave specular highlights out of the normals' fit (docs/pipeline.md, stage 3)");
  add_horizon_method_option(*command, options->horizon_method);
  command->add_flag("--no-white", options->no_white,
                    "process the capture without its white references, as an import without "
                    "one (each lamp's field estimated from the targets)");
  command->callback([&run, options] { run = [options] { return run_eval(*options); }; });
}

}  // namespace horizon::cli
