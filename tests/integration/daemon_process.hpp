#pragma once

// The integration tests' harness: a sim rig written into a temporary folder,
// and the real horizond started on it, waited for, stopped (SIGTERM) or
// killed (SIGKILL) as systemd or a crash would.

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scratch_dir.hpp"

namespace horizon::integration {

namespace fs = std::filesystem;

// The binaries under test (compile definitions set by tests/CMakeLists.txt).
fs::path horizond_binary();
fs::path horizon_binary();

using horizon::testing::ScratchDir;

// What a test changes on the example sim rig (config/rig.sim.json). Small
// frames and short but real settle and exposure times keep the suite fast,
// under the sanitizers too.
struct RigOptions {
  int width = 160;
  int height = 120;
  int settle_ms = 40;
  double exposure_us = 20000.0;
  double latency_ms = 5.0;
  int frame_retries = 0;  // a camera timeout costs the whole frame timeout (2 s)
  std::uint64_t seed = 1;
  std::string scene = "small-objects";
  std::string relays_backend = "sim";  // "usb-hid": a board this machine lacks
  std::string token_file;              // api.token_file; empty: none
};

// The files of one test rig: the config, and the state it points at.
struct RigFiles {
  fs::path config;       // FOLDER/rig.json
  fs::path state_dir;    // FOLDER/state
  fs::path relay_state;  // FOLDER/relays.state, the sim board's contacts
  int port = 0;          // a free loopback port
};

nlohmann::json sim_rig_json(const RigOptions& options, const RigFiles& files);
RigFiles write_rig(const fs::path& folder, const RigOptions& options);

// A loopback TCP port nothing listened on a moment ago.
int free_loopback_port();

// The sim board's contacts as its state file says (empty when absent).
std::vector<bool> relay_state(const fs::path& state_file);
void write_relay_state(const fs::path& state_file, const std::vector<bool>& contacts);
// Polls the state file (the daemon rewrites it on every switch) until
// `channel` reads on; false when `timeout` passes first.
bool wait_relay_on(const fs::path& state_file, int channel, std::chrono::milliseconds timeout);

// The processes whose parent is `pid` (for horizond: its lamp guardian).
std::vector<pid_t> child_processes(pid_t pid);
// Whether `pid` has ended: gone, or a zombie nobody reaps (a container's
// init may leave orphans unreaped).
bool process_ended(pid_t pid);
// Polls until `pid` has ended; false when `timeout` passes first.
bool wait_process_ended(pid_t pid, std::chrono::milliseconds timeout);

struct ProgramRun {
  int exit_code = -1;  // -N: killed by signal N; -1000: timed out (killed)
  std::string output;  // stdout and stderr, interleaved
  std::chrono::milliseconds took{0};
};

// Runs a program to its end (killed after `timeout`).
ProgramRun run_program(const std::vector<std::string>& argv,
                       std::chrono::milliseconds timeout = std::chrono::seconds(60));

// horizond --config RIG --state-dir DIR --listen 127.0.0.1:PORT.
class DaemonProcess {
 public:
  explicit DaemonProcess(RigFiles rig, std::vector<std::string> extra_args = {});
  // SIGKILL if still running: a failed test leaves no daemon behind.
  ~DaemonProcess();
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  // Spawns horizond and waits until GET /status answers 200. Throws with the
  // daemon's output when it exits first or does not answer in time.
  void start(std::chrono::milliseconds timeout = std::chrono::seconds(60));
  // SIGTERM, then waits; the exit code (-N for a signal, -1000 on timeout).
  int stop(std::chrono::milliseconds timeout = std::chrono::seconds(30));
  // SIGKILL, as a crash or the OOM killer; returns -9 once it is gone.
  int kill_hard();
  // Sends `signal` (SIGKILL, SIGABRT, SIGSEGV, ...) and waits until horizond
  // has died of it, then until its lamp guardian has switched the lamps off
  // and ended (at most 10 s), so the relay board is settled; the exit code.
  int kill_with(int signal);
  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  // horizond's lamp guardian (its one child), -1 when there is none.
  pid_t guardian_pid() const;

  int port() const { return rig_.port; }
  const RigFiles& rig() const { return rig_; }
  // What horizond wrote to stdout and stderr so far.
  std::string output() const;
  // When start() spawned it, on the steady clock.
  std::chrono::steady_clock::time_point started_at() const { return started_at_; }

 private:
  std::optional<int> wait_exit(std::chrono::milliseconds timeout);
  bool answers_status() const;

  RigFiles rig_;
  std::vector<std::string> extra_args_;
  fs::path log_file_;
  pid_t pid_ = -1;
  std::chrono::steady_clock::time_point started_at_{};
};

}  // namespace horizon::integration
