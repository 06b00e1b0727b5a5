#pragma once

// horizond assembled: everything the daemon owns, built in the order each part
// needs the last and torn down in reverse. Start-up failures are one sentence
// naming the file, JSON path or device (StartupFailure).
//
//   config -> session store (its lock first, so a second horizond on the same
//   state directory stops before touching the relays of the first) -> backends
//   -> lamp guard (all lamps off) -> lamp ledger -> operator prompts ->
//   sequencer -> HTTP server with the routes -> the lamp guardian's watch ->
//   start

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "horizon/config/rig_config.hpp"
#include "horizon/daemon/api/routes.hpp"
#include "horizon/daemon/app/service_notifier.hpp"
#include "horizon/daemon/store/records.hpp"
#include "horizon/drivers/sim_rig.hpp"

namespace horizon::daemon {

class Guardian;
class Sequencer;

// Why horizond cannot start, in one line, e.g.
// "rig.json: api.token_file: cannot read /etc/horizond/token (No such file or directory)".
class StartupFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DaemonOptions {
  std::string source;  // names the config in messages (its path)
  // Overrides of the config (horizond's command line).
  std::optional<std::filesystem::path> state_dir;
  std::optional<std::string> listen_address;
  std::optional<int> port;  // 0: any free port (tests)
  drivers::SimRigOverrides sim;
  // Null: no service manager is told anything.
  std::shared_ptr<ServiceNotifier> notifier;
  // horizond's lamp guardian (horizon/daemon/all_off/guardian.hpp), null in
  // tests without one. When it dies the lamp guard locks every lamp out, the
  // error is logged and published, and GET /status warns, until a restart.
  std::shared_ptr<Guardian> guardian;
  std::chrono::milliseconds keep_alive{std::chrono::seconds(10)};
};

// "127.0.0.1:8470", "[::1]:8470" -> address and port; std::invalid_argument otherwise.
std::pair<std::string, int> parse_listen(const std::string& text);

class Daemon {
 public:
  // Builds every part (lamps off); StartupFailure when one cannot be built.
  Daemon(config::RigConfig rig, DaemonOptions options);
  // stop(), then the parts in reverse order (the guard switches all off again).
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Listens (StartupFailure when the port is taken), then READY=1.
  void start();
  // STOPPING=1, cancels the job (lamps off at once), stops the API, waits for
  // the job to leave its session consistent, all lamps off. Idempotent.
  void stop();

  int port() const;
  Sequencer& sequencer();
  // The API with every route (its offline exchange serves the HTTP fuzz target).
  api::HttpServer& http();
  // Set on a sim rig (its bench, relays and camera), null otherwise.
  const api::SimControls* sim() const;
  const RecoveryReport& recovery() const;

 private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
};

}  // namespace horizon::daemon
