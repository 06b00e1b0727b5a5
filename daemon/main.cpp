// horizond: the capture bench's daemon. Until the acquisition daemon lands
// (issue 7) its one mode is `--all-off`, which systemd's ExecStopPost runs.

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>

#include "all_off/all_off.hpp"
#include "horizon/common/logging.hpp"
#include "horizon/common/version.hpp"

namespace {

constexpr int kExitNotBuilt = 2;
constexpr int kExitBadUsage = 2;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"horizond: the horizon capture bench's daemon", "horizond"};
  app.set_version_flag("--version", std::string(horizon::version()));
  bool all_off = false;
  std::string config_path;
  std::string log_level = "warn";
  app.add_flag("--all-off", all_off,
               "switch every lamp of the rig off and exit (systemd's ExecStopPost)");
  app.add_option("--config", config_path, "the rig config, e.g. /etc/horizond/rig.json");
  app.add_option("--log-level", log_level,
                 "trace, debug, info, warn, error, critical or off (default: warn)")
      ->check([](const std::string& level) {
        return horizon::parse_log_level(level) ? "" : "unknown log level '" + level + "'";
      });
  CLI11_PARSE(app, argc, argv);

  horizon::setup_logging("horizond", log_level);
  if (!all_off) {
    std::cerr << "horizond: the acquisition daemon is not built yet (it arrives with issue 7); "
                 "the only mode is: horizond --all-off --config RIG.json\n";
    return kExitNotBuilt;
  }
  if (config_path.empty()) {
    std::cerr << "horizond: --all-off needs the rig config: horizond --all-off --config RIG.json\n";
    return kExitBadUsage;
  }
  try {
    return horizon::daemon::run_all_off(config_path, std::cout, std::cerr);
  } catch (const std::exception& error) {
    std::cerr << "horizond: " << config_path << ": " << error.what() << "\n";
    return 1;
  }
}
