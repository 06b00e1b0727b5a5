// horizond: the capture bench's daemon (docs/api.md, docs/systemd.md).
//
//   horizond --config RIG.json [--state-dir DIR] [--listen ADDR:PORT] [--log-level L]
//       serves the API, runs calibrations and captures; tells systemd READY,
//       STATUS, WATCHDOG and STOPPING (Type=notify); SIGTERM or SIGINT cancels
//       the job (lamps off at once), stops the API, switches all off, exits 0.
//   horizond --all-off --config RIG.json
//       switches every lamp off and exits: systemd's ExecStopPost, so a crash
//       never leaves a lamp on.
//
// A start-up error (config, device, state directory, port) is one line naming
// the file, JSON path or device, and exit status 1.

#include <CLI/CLI.hpp>
#include <csignal>
#include <exception>
#include <iostream>
#include <optional>
#include <string>

#include "all_off/all_off.hpp"
#include "horizon/common/logging.hpp"
#include "horizon/common/version.hpp"
#include "horizon/config/load.hpp"
#include "horizon/daemon/app/daemon.hpp"

namespace {

constexpr int kExitBadUsage = 2;
constexpr int kExitStartupFailed = 1;

struct Options {
  bool all_off = false;
  std::string config_path;
  std::string state_dir;
  std::string listen;
  std::string log_level = "warn";
  bool log_level_given = false;
};

// SIGTERM and SIGINT are blocked in every thread (the mask is inherited, so it
// is set before any thread starts) and taken by sigwait on the main thread:
// the shutdown runs as ordinary code, not in a signal handler.
sigset_t block_stop_signals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  return signals;
}

horizon::daemon::DaemonOptions daemon_options(const Options& options) {
  horizon::daemon::DaemonOptions out;
  out.source = options.config_path;
  if (!options.state_dir.empty()) {
    out.state_dir = options.state_dir;
  }
  if (!options.listen.empty()) {
    const auto [address, port] = horizon::daemon::parse_listen(options.listen);
    out.listen_address = address;
    out.port = port;
  }
  out.notifier = horizon::daemon::systemd_notifier();
  return out;
}

int serve(const Options& options) {
  const sigset_t signals = block_stop_signals();
  // A client that hangs up mid-reply must cost its connection, not the daemon.
  std::signal(SIGPIPE, SIG_IGN);
  horizon::config::RigConfig rig;
  try {
    rig = horizon::config::load_rig_config(options.config_path);
  } catch (const horizon::config::ConfigError& error) {
    std::cerr << "horizond: " << error.what() << "\n";
    return kExitStartupFailed;
  }
  if (!options.log_level_given) {
    horizon::set_log_level(rig.log_level);
  }
  std::optional<horizon::daemon::Daemon> daemon;
  try {
    daemon.emplace(rig, daemon_options(options));
    daemon->start();
  } catch (const std::exception& error) {
    std::cerr << "horizond: " << error.what() << "\n";
    return kExitStartupFailed;
  }
  int signal = 0;
  sigwait(&signals, &signal);
  std::cerr << "horizond: " << (signal == SIGINT ? "SIGINT" : "SIGTERM")
            << ": stopping (lamps off)\n";
  daemon->stop();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"horizond: the horizon capture bench's daemon", "horizond"};
  app.set_version_flag("--version", std::string(horizon::version()));
  Options options;
  app.add_flag("--all-off", options.all_off,
               "switch every lamp of the rig off and exit (systemd's ExecStopPost)");
  app.add_option("--config", options.config_path, "the rig config, e.g. /etc/horizond/rig.json");
  app.add_option("--state-dir", options.state_dir,
                 "sessions and calibrations (default: the config's state_dir)");
  app.add_option("--listen", options.listen,
                 "ADDRESS:PORT of the API (default: the config's api.listen_address and api.port)");
  CLI::Option* level =
      app.add_option("--log-level", options.log_level,
                     "trace, debug, info, warn, error, critical or off (default: the config's "
                     "log_level; warn for --all-off)")
          ->check([](const std::string& name) {
            return horizon::parse_log_level(name) ? "" : "unknown log level '" + name + "'";
          });
  CLI11_PARSE(app, argc, argv);
  options.log_level_given = level->count() > 0;

  horizon::setup_logging("horizond", options.log_level);
  if (options.config_path.empty()) {
    std::cerr << (options.all_off
                      ? "horizond: --all-off needs the rig config: horizond --all-off --config "
                        "RIG.json\n"
                      : "horizond: needs the rig config: horizond --config RIG.json\n");
    return kExitBadUsage;
  }
  if (!options.all_off) {
    return serve(options);
  }
  try {
    return horizon::daemon::run_all_off(options.config_path, std::cout, std::cerr);
  } catch (const std::exception& error) {
    std::cerr << "horizond: " << options.config_path << ": " << error.what() << "\n";
    return 1;
  }
}
