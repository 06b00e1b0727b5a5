#pragma once

// The routes' tests run the whole daemon in-process (horizon::daemon::Daemon:
// store, sim backends, lamp guard, a real Sequencer, the HTTP server on
// 127.0.0.1 and a free port) on a small, fast sim rig, and talk to it with
// httplib's client as the CLI would.

#include <httplib.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "horizon/config/rig_config.hpp"
#include "horizon/daemon/app/daemon.hpp"
#include "horizon/daemon/app/service_notifier.hpp"
#include "store_fixtures.hpp"

namespace horizon::daemon::testing {

// The standard sim rig at 320x240, no camera latency, a 2 ms exposure and a
// 10 ms settle, its relay state file and state directory under `dir`.
config::RigConfig small_sim_rig(const std::filesystem::path& dir);

// Records what the daemon tells its service manager.
class RecordingNotifier final : public ServiceNotifier {
 public:
  explicit RecordingNotifier(std::optional<std::chrono::microseconds> watchdog = std::nullopt)
      : watchdog_(watchdog) {}
  void notify(const std::string& assignment) override;
  std::optional<std::chrono::microseconds> watchdog_period() const override { return watchdog_; }
  std::vector<std::string> messages() const;

 private:
  std::optional<std::chrono::microseconds> watchdog_;
  mutable std::mutex mutex_;
  std::vector<std::string> messages_;
};

class DaemonUnderTest {
 public:
  using RigChange = std::function<void(config::RigConfig&, const std::filesystem::path& dir)>;
  // small_sim_rig of a fresh folder, changed by `change` before the daemon starts.
  explicit DaemonUnderTest(const RigChange& change = {}, DaemonOptions options = {});

  Daemon& daemon() { return *daemon_; }
  int port() const { return daemon_->port(); }
  const std::filesystem::path& dir() const { return dir_.path(); }
  std::unique_ptr<httplib::Client> client() const;

  httplib::Result get(const std::string& path) const;
  httplib::Result post(const std::string& path, const std::string& body = "{}") const;
  httplib::Result del(const std::string& path) const;
  nlohmann::json status() const;

  // Answers every prompt through POST /continue until job `id` ends (a job
  // just queued may not show in the status yet); its final state
  // ("complete", "failed", "interrupted").
  std::string finish_job(const std::string& id,
                         std::chrono::seconds timeout = std::chrono::seconds(120)) const;
  // Waits until a prompt of job `id` is pending; its id, or 0 when the job ended first.
  std::uint64_t wait_for_prompt(const std::string& id,
                                std::chrono::seconds timeout = std::chrono::seconds(60)) const;
  // POST /calibrations and the job to its end; the set's id.
  std::string calibrate() const;
  // POST /sessions and the job to its end; the session's id.
  std::string capture(const std::string& name = "small-objects") const;

 private:
  // First: the rig's paths lie in it.
  ScratchDir dir_{"horizon-routes-test", ScratchDir::Medium::memory_if_available};
  std::unique_ptr<Daemon> daemon_;
};

// The body of a JSON reply (a test failure, and null, when it is not JSON).
nlohmann::json body_of(const httplib::Result& result);

// The reply is the API error `code` with `status` and a message for the technician.
void expect_error(const httplib::Result& result, int status, const std::string& code);

}  // namespace horizon::daemon::testing
