// `horizon process SESSION --out DIR`: the pipeline, offline, from a session
// folder to a maps folder. The maps are written to a temporary folder beside
// DIR and renamed into place only when complete, so a failure never leaves a
// partial maps folder.

#include <unistd.h>

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>
#include <system_error>

#include "commands.hpp"
#include "horizon/pipeline/debug_images.hpp"
#include "horizon/pipeline/io/atomic_file.hpp"
#include "horizon/pipeline/io/format_error.hpp"
#include "horizon/pipeline/io/maps.hpp"
#include "horizon/pipeline/io/session.hpp"
#include "horizon/pipeline/io/sha256.hpp"
#include "horizon/pipeline/runner.hpp"
#include "output_path.hpp"
#include "pipeline_options.hpp"
#include "progress.hpp"

namespace horizon::cli {
namespace {

namespace fs = std::filesystem;

struct ProcessOptions {
  fs::path session;
  fs::path out;
  bool force = false;
  bool drop_highlights = false;
  std::string horizon_method = "height_field";
  bool debug = false;
};

// debug/ inside the staged maps folder: the per-lamp images and their summary,
// and the fitted height field when the horizon method made one.
void write_debug(const fs::path& maps, const pipeline::PipelineResult& result) {
  const fs::path folder = maps / "debug";
  fs::create_directories(folder);
  for (const pipeline::DebugImage& debug : pipeline::debug_images(result)) {
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", debug.image, png))
      throw std::runtime_error("could not encode debug/" + debug.file);
    pipeline::write_file_atomically(folder / debug.file, png);
  }
  if (!result.height.height_mm.empty()) {
    // The fitted heights as they are (32-bit float mm), for measuring.
    std::vector<unsigned char> tiff;
    if (!cv::imencode(".tiff", result.height.height_mm, tiff))
      throw std::runtime_error("could not encode debug/height_mm.tiff");
    pipeline::write_file_atomically(folder / "height_mm.tiff", tiff);
  }
  pipeline::write_file_atomically(folder / "summary.json",
                                  pipeline::debug_summary(result).dump(2) + "\n");
}

fs::path staging_folder(const fs::path& out) {
  const fs::path parent = fs::absolute(out).parent_path();
  return parent / ("." + out.filename().string() + ".partial-" + std::to_string(getpid()));
}

// Moves the finished maps into place. An existing folder (only reached with
// --force) is moved aside first and removed once the new one is in place.
void publish(const fs::path& staged, const fs::path& out) {
  if (!fs::exists(out)) {
    fs::rename(staged, out);
    return;
  }
  const fs::path old = staged.string() + ".old";
  fs::rename(out, old);
  fs::rename(staged, out);
  fs::remove_all(old);
}

void print_timings(const pipeline::PipelineResult& result) {
  double total = 0.0;
  std::cerr << "timings:\n";
  for (const auto& timing : result.timings) {
    std::cerr << "  " << std::left << std::setw(12) << timing.stage << std::right << std::fixed
              << std::setprecision(3) << std::setw(8) << timing.seconds << " s\n";
    total += timing.seconds;
  }
  std::cerr << "  " << std::left << std::setw(12) << "total" << std::right << std::setw(8) << total
            << " s\n";
}

int run_process(const ProcessOptions& options) {
  if (!may_write_output("process", options.out, "--out", options.force))
    return kExitFailure;
  pipeline::Session session;
  try {
    session = pipeline::read_session(options.session);
  } catch (const pipeline::FormatError& error) {
    std::cerr << options.session.string() << ": not a sound session folder\n"
              << error.what() << "\n";
    return kExitFailure;
  }
  pipeline::PipelineParams params;
  params.normals.drop_highlights = options.drop_highlights;
  params.horizon.method = horizon_method(options.horizon_method);
  ProgressBar bar("processing " + session.manifest.id);
  pipeline::PipelineResult result;
  try {
    result = pipeline::run_pipeline(session, params, [&](std::string_view stage, double fraction) {
      bar.update(stage, fraction);
    });
  } catch (const pipeline::PipelineError& error) {
    bar.finish();
    std::cerr << "horizon process: " << error.what() << "\n";
    return kExitFailure;
  }
  bar.finish();
  const std::string session_sha = pipeline::sha256_file(options.session / "session.json");
  const fs::path staged = staging_folder(options.out);
  try {
    pipeline::write_maps(staged, pipeline::to_maps(result, session, params, session_sha));
    if (options.debug)
      write_debug(staged, result);
    publish(staged, options.out);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(staged, ignored);
    throw;
  }
  print_timings(result);
  std::cout << "maps written to " << options.out.string() << "\n";
  return kExitOk;
}

}  // namespace

void add_process_command(CLI::App& app, Action& run) {
  auto options = std::make_shared<ProcessOptions>();
  CLI::App* command = app.add_subcommand(
      "process", "Run the horizon pipeline on a session folder and write a maps folder");
  command->add_option("SESSION", options->session, "session folder (horizon-session/1)")
      ->required()
      ->check(CLI::ExistingDirectory);
  command->add_option("--out,-o", options->out, "maps folder to write (must not exist)")
      ->required();
  command->add_flag("--force", options->force,
                    "replace --out if it exists, once the new maps are complete");
  command->add_flag("--drop-highlights", options->drop_highlights,
                    "leave specular highlights out of the normals' fit (polished metal, glossy "
                    "prints; docs/pipeline.md, stage 3)");
  add_horizon_method_option(*command, options->horizon_method);
  command->add_flag("--debug", options->debug,
                    "also write debug/: per lamp the shadow threshold, masks, cast/attached "
                    "labels and ridges");
  command->callback([&run, options] { run = [options] { return run_process(*options); }; });
}

}  // namespace horizon::cli
