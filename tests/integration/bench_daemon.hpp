#pragma once

// One test's daemon: a sim rig in a temporary folder (optionally with a copy
// of the prepared calibration), horizond on it, a client and its event stream.

#include <gtest/gtest.h>

#include <exception>
#include <memory>

#include "api_client.hpp"
#include "daemon_process.hpp"

namespace horizon::integration {

class BenchDaemon {
 public:
  explicit BenchDaemon(RigOptions options = {});
  // The event stream goes before the daemon; a running daemon is killed.
  ~BenchDaemon();
  BenchDaemon(const BenchDaemon&) = delete;
  BenchDaemon& operator=(const BenchDaemon&) = delete;

  // Copies the prepared bench's calibration into the state directory
  // (throws when the prepared bench could not be made).
  void use_prepared_calibration();
  // Rewrites the rig config (same state, board and port) for the next start.
  void change_options(const RigOptions& options);
  // Starts horizond (again, after a stop or kill) and follows its events
  // from the first one it kept.
  void start();
  int stop();       // SIGTERM: the exit code
  int kill_hard();  // SIGKILL
  // SIGKILL, SIGABRT, ...; returns once horizond and its lamp guardian ended.
  int kill_with(int signal);

  const fs::path& folder() const { return dir_.path(); }
  const RigFiles& rig() const { return rig_; }
  const RigOptions& options() const { return options_; }
  DaemonProcess& daemon() { return *daemon_; }
  const ApiClient& api() const { return *api_; }
  EventStream& events() { return *events_; }
  fs::path session(const std::string& id) const;

 private:
  ScratchDir dir_;
  RigOptions options_;
  RigFiles rig_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<ApiClient> api_;
  std::unique_ptr<EventStream> events_;
};

// Runs a test's body, failing the test with the message when it throws
// (the harness throws with the events so far and the daemon's output).
template <class Body>
void run_or_fail(Body&& body) {
  try {
    body();
  } catch (const std::exception& error) {
    ADD_FAILURE() << error.what();
  }
}

}  // namespace horizon::integration
