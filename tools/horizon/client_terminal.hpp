#pragma once

// The terminal side of the daemon's job commands: the progress bar, Enter at
// a prompt, and Ctrl-C turned into a cancel instead of a dead client that
// leaves the job waiting.

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <memory>
#include <string>

#include "horizon/client/daemon_client.hpp"
#include "horizon/client/job.hpp"
#include "progress.hpp"

namespace horizon::cli {

// The job's steps on stderr through ProgressBar: redrawn in place on a
// terminal, one line per step otherwise.
class BarDisplay final : public client::JobDisplay {
 public:
  explicit BarDisplay(std::string task) : task_(std::move(task)) {}
  void progress(const std::string& step, double fraction) override;
  void line(const std::string& text) override;

 private:
  std::string task_;
  std::unique_ptr<ProgressBar> bar_;
};

// Enter on stdin (which may be a terminal, a pipe or /dev/null).
class StdinConsole final : public client::OperatorConsole {
 public:
  Answer wait(std::chrono::milliseconds timeout) override;
};

// While alive, the first SIGINT (and SIGTERM) sets interrupted(); a second
// SIGINT ends the process as usual, for a daemon that does not answer.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  const std::atomic<bool>& interrupted() const;
};

// --url and --token-file on a client subcommand; resolved when it runs.
struct DaemonOptions {
  std::string url;
  std::string token_file;
  void add_to(CLI::App& command);
  client::Endpoint endpoint() const;
};

}  // namespace horizon::cli
