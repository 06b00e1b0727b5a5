// horizond: the capture bench's daemon (docs/api.md, docs/systemd.md).
//
//   horizond --config RIG.json [--state-dir DIR] [--listen ADDR:PORT] [--log-level L]
//       forks its lamp guardian first, which switches every lamp off once
//       horizond is gone by any cause (all_off/guardian.hpp); serves the API,
//       runs calibrations and captures; tells systemd READY, STATUS, WATCHDOG
//       and STOPPING (Type=notify); SIGTERM or SIGINT cancels the job (lamps
//       off at once), stops the API, switches all off, lets the guardian
//       switch all off again and waits for it, exits 0.
//   horizond --all-off --config RIG.json
//       switches every lamp off and exits: systemd's ExecStopPost, so a crash
//       never leaves a lamp on.
//
// A start-up error (config, device, state directory, port) is one line naming
// the file, JSON path or device, and exit status 1.

#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <exception>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

#include "horizon/common/logging.hpp"
#include "horizon/common/version.hpp"
#include "horizon/config/load.hpp"
#include "horizon/daemon/all_off/all_off.hpp"
#include "horizon/daemon/all_off/guardian.hpp"
#include "horizon/daemon/app/daemon.hpp"
#include "horizon/daemon/app/token_file.hpp"
#include "horizon/drivers/registry.hpp"

namespace {

constexpr int kExitBadUsage = 2;
constexpr int kExitStartupFailed = 1;
// How long a stopping horizond waits for its guardian's own all-off: its
// retries on a busy relay device, and a margin.
constexpr std::chrono::seconds kGuardianWindDown{15};

struct Options {
  bool all_off = false;
  bool guardian = false;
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

horizon::daemon::DaemonOptions daemon_options(const Options& options,
                                              std::shared_ptr<horizon::daemon::Guardian> guardian) {
  horizon::daemon::DaemonOptions out;
  out.source = options.config_path;
  out.guardian = std::move(guardian);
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

// What the guardian does once horizond is gone: the all-off of --all-off.
// After a death it says everything. After a clean stop, which switched
// everything off already, it says one line: that all is off, or why the
// relays could not be reached.
int guardian_all_off(const horizon::config::RigConfig& rig, const std::string& path,
                     horizon::daemon::DaemonEnd end) {
  const auto open = [&] { return horizon::drivers::open_relay_bank(rig, path); };
  if (end == horizon::daemon::DaemonEnd::Died) {
    return horizon::daemon::switch_every_lamp_off(rig, path, open, std::cerr, std::cerr);
  }
  std::ostringstream each_lamp;
  std::ostringstream why;
  const int status = horizon::daemon::switch_every_lamp_off(rig, path, open, each_lamp, why);
  if (status == horizon::daemon::kAllOff) {
    spdlog::info("every lamp switched off again after horizond stopped");
  }
  // Its lines name the guardian, not horizond, whose own error came first.
  std::istringstream lines(why.str());
  for (std::string line; std::getline(lines, line);) {
    const std::string_view own = "horizond: ";
    std::cerr << "horizond guardian: " << (line.rfind(own, 0) == 0 ? line.substr(own.size()) : line)
              << "\n";
  }
  return status;
}

// The guardian is horizond again (guardian.hpp says why not a bare fork),
// started before any device is open. Once horizond is gone (a clean stop, a
// crash, kill -9) it opens the relays through the same code as --all-off and
// switches every channel off.
std::shared_ptr<horizon::daemon::Guardian> start_guardian(const horizon::config::RigConfig& rig,
                                                          const Options& options) {
  const std::string level = options.log_level_given ? options.log_level : rig.log_level;
  return horizon::daemon::Guardian::start(
      "/proc/self/exe",
      {"horizond", "--guardian", "--config", options.config_path, "--log-level", level});
}

// `horizond --guardian`, as start_guardian runs it: the link on its fd 3.
int be_guardian(const Options& options) {
  struct stat link {};
  if (::fstat(horizon::daemon::kGuardianLinkFd, &link) != 0 || !S_ISSOCK(link.st_mode)) {
    std::cerr << "horizond: --guardian is how horizond starts its own lamp guardian; it is not "
                 "run by hand\n";
    return kExitBadUsage;
  }
  horizon::setup_logging("horizond-guardian", options.log_level);
  horizon::config::RigConfig rig;
  try {
    rig = horizon::config::load_rig_config(options.config_path);
  } catch (const horizon::config::ConfigError& error) {
    std::cerr << "horizond guardian: " << error.what() << "\n";
    return horizon::daemon::kAllOffBadConfig;
  }
  return horizon::daemon::run_guardian(
      horizon::daemon::kGuardianLinkFd,
      [&](horizon::daemon::DaemonEnd end) {
        return guardian_all_off(rig, options.config_path, end);
      },
      std::cerr);
}

// Runs the daemon until SIGTERM or SIGINT; the exit status. The daemon and
// its relays are closed when this returns.
int run_daemon(const horizon::config::RigConfig& rig, const Options& options,
               std::shared_ptr<horizon::daemon::Guardian> guardian, const sigset_t& signals) {
  std::optional<horizon::daemon::Daemon> daemon;
  try {
    daemon.emplace(rig, daemon_options(options, std::move(guardian)));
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
  try {
    // Checked before anything starts, so a bad token file costs only its one
    // line (the daemon reads it again when it builds its HTTP server).
    if (!rig.api.token_file.empty()) {
      horizon::daemon::read_token_file(rig.api.token_file, options.config_path);
    }
  } catch (const std::exception& error) {
    std::cerr << "horizond: " << error.what() << "\n";
    return kExitStartupFailed;
  }
  std::shared_ptr<horizon::daemon::Guardian> guardian;
  try {
    guardian = start_guardian(rig, options);
  } catch (const std::exception& error) {
    std::cerr << "horizond: cannot start the lamp guardian: " << error.what() << "\n";
    return kExitStartupFailed;
  }
  const int status = run_daemon(rig, options, guardian, signals);
  const std::string how = guardian->release(kGuardianWindDown);
  if (how == horizon::daemon::kGuardianDone) {
    spdlog::info("the lamp guardian switched every lamp off again and exited");
  } else if (how.rfind("exited with status", 0) != 0) {
    // Killed, or still at work; an exit status of its own it has explained.
    spdlog::error("the lamp guardian (pid {}) {}", guardian->pid(), how);
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"horizond: the horizon capture bench's daemon", "horizond"};
  app.set_version_flag("--version", std::string(horizon::version()));
  Options options;
  app.add_flag("--all-off", options.all_off,
               "switch every lamp of the rig off and exit (systemd's ExecStopPost)");
  // Hidden: horizond starts its lamp guardian this way (start_guardian).
  app.add_flag("--guardian", options.guardian)->group("");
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
  if (options.guardian) {
    return be_guardian(options);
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
