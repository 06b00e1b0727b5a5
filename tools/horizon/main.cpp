// horizon: the command-line tool. Drives the daemon, and runs the pipeline,
// the simulator, relighting and evaluation offline.

#include <spdlog/spdlog.h>

#include <cstdio>
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "horizon/common/logging.hpp"
#include "horizon/common/version.hpp"
#include "horizon/config/load.hpp"

int main(int argc, char** argv) {
  using namespace horizon::cli;
  CLI::App app{"horizon: capture and process horizon maps of bumpy surfaces", "horizon"};
  app.set_version_flag("--version", std::string(horizon::version()));
  std::string log_level = "warn";
  app.add_option("--log-level", log_level,
                 "trace, debug, info, warn, error, critical or off (default: warn)")
      ->check([](const std::string& level) {
        return horizon::parse_log_level(level) ? "" : "unknown log level '" + level + "'";
      });
  app.require_subcommand(1);

  Action run;
  // Subcommands register here.
  add_check_config_command(app, run);
  add_client_commands(app, run);
  add_eval_command(app, run);
  add_hw_check_command(app, run);
  add_import_command(app, run);
  add_inspect_command(app, run);
  add_process_command(app, run);
  add_relight_command(app, run);
  add_synth_command(app, run);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int status = app.exit(error);
    return status == 0 ? kExitOk : kExitBadConfig;
  }

  horizon::setup_logging("horizon", log_level);
  try {
    return run ? run() : kExitFailure;
  } catch (const horizon::config::ConfigError& error) {
    std::cerr << error.what() << "\n";
    return kExitBadConfig;
  } catch (const std::exception& error) {
    std::cerr << "horizon: " << error.what() << "\n";
    return kExitFailure;
  }
}
