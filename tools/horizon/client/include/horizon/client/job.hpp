#pragma once

// `horizon calibrate`, `capture` and `resume`: start a job on the daemon,
// follow its events to its end, answer its prompts, and cancel it on Ctrl-C.
// The terminal is behind two small interfaces (what is shown, what the
// operator types) so tests drive it without one.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <ostream>
#include <string>

#include "horizon/client/daemon_client.hpp"

namespace horizon::client {

// Exit statuses of the client commands (tools/horizon/commands.hpp has 0, 1, 2).
inline constexpr int kJobComplete = 0;
inline constexpr int kJobFailed = 1;
inline constexpr int kJobInterrupted = 130;  // Ctrl-C: the shell's 128 + SIGINT

enum class JobKind { Calibration, Capture, Resume };

struct JobRequest {
  JobKind kind = JobKind::Capture;
  std::string name;        // calibration or capture: the id's suffix (may be empty)
  std::string session_id;  // resume: the session to finish
};

// What the operator sees while a job runs.
class JobDisplay {
 public:
  virtual ~JobDisplay() = default;
  // `step` is the daemon's sentence ("target under lamp NE"); `fraction` of the whole job.
  virtual void progress(const std::string& step, double fraction) = 0;
  // Any other line: prompts, warnings, faults, the outcome. Ends a progress line first.
  virtual void line(const std::string& text) = 0;
};

// One line per event, for logs and tests.
class PlainDisplay final : public JobDisplay {
 public:
  explicit PlainDisplay(std::ostream& out) : out_(out) {}
  void progress(const std::string& step, double fraction) override;
  void line(const std::string& text) override;

 private:
  std::ostream& out_;
  std::string last_step_;
};

// The operator's answer to a prompt, typed at the terminal.
class OperatorConsole {
 public:
  enum class Answer { Continue, Nothing, Closed };
  virtual ~OperatorConsole() = default;
  // Waits up to `timeout` for Enter. Closed: there is no terminal to answer
  // from (stdin at its end), so only the bench's button or the API can.
  virtual Answer wait(std::chrono::milliseconds timeout) = 0;
};

struct JobOptions {
  bool assume_yes = false;  // --yes: answer every prompt at once
  std::chrono::milliseconds stream_timeout{std::chrono::seconds(10)};
  // How long a dropped event stream is asked for again before the daemon counts as gone.
  std::chrono::milliseconds reconnect_for{std::chrono::seconds(5)};
  // After Ctrl-C: how long to wait for the daemon to report the cancelled job.
  std::chrono::milliseconds cancel_wait{std::chrono::seconds(10)};
};

// Runs the job to its end. `interrupted` is set by the SIGINT handler (or a
// test): the job is cancelled (POST /cancel, all lamps off) and the result is
// kJobInterrupted. Refusals and lost connections are written to `errors`.
int run_job(DaemonClient& daemon, const JobRequest& request, const JobOptions& options,
            JobDisplay& display, OperatorConsole& console, std::ostream& out, std::ostream& errors,
            const std::atomic<bool>& interrupted);

const char* job_kind_name(JobKind kind);  // "calibration", "capture", "resume"

}  // namespace horizon::client
