// Follows one job from its start request to its job_done event (docs/api.md
// "Events"). The event stream is opened before the job is started, so not
// even the job's first prompt can be missed.

#include <cmath>
#include <optional>
#include <string>

#include "horizon/client/event_stream.hpp"
#include "horizon/client/job.hpp"
#include "job_report.hpp"
#include "json_fields.hpp"

namespace horizon::client {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

// How often the loop looks at Ctrl-C and the terminal while no event comes.
constexpr auto kTick = 100ms;
// A daemon that does not say "idle" after a job costs this much, no more.
constexpr auto kIdleWait = 2s;

std::string start_path(const JobRequest& request) {
  switch (request.kind) {
    case JobKind::Calibration:
      return "/calibrations";
    case JobKind::Capture:
      return "/sessions";
    case JobKind::Resume:
      return "/sessions/" + request.session_id + "/resume";
  }
  return "/sessions";
}

json start_body(const JobRequest& request) {
  json body = json::object();
  if (request.kind != JobKind::Resume && !request.name.empty())
    body["name"] = request.name;
  return body;
}

struct PendingPrompt {
  std::uint64_t id = 0;
  std::string message;
  bool answered = false;
};

class JobFollower {
 public:
  JobFollower(DaemonClient& daemon, const JobRequest& request, const JobOptions& options,
              JobDisplay& display, OperatorConsole& console, std::ostream& out,
              std::ostream& errors, const std::atomic<bool>& interrupted)
      : daemon_(daemon),
        request_(request),
        options_(options),
        display_(display),
        console_(console),
        out_(out),
        errors_(errors),
        interrupted_(interrupted),
        kind_(job_kind_name(request.kind)) {}

  int run();

 private:
  bool handle(const ServerEvent& event);  // true when the job ended
  // The daemon frees its job slot just after job_done and then says "idle":
  // waiting for that lets the next command (capture after calibrate) start.
  void wait_until_idle(EventStream& stream);
  void on_prompt(const json& data);
  void answer_prompt();
  void ask_console();
  int finish(const json& data);
  std::optional<int> check_job_after_reconnect();
  int cancel_job(EventStream& stream);
  bool ours(const json& data) const { return string_field(data, "id") == job_id_; }

  DaemonClient& daemon_;
  const JobRequest& request_;
  const JobOptions& options_;
  JobDisplay& display_;
  OperatorConsole& console_;
  std::ostream& out_;
  std::ostream& errors_;
  const std::atomic<bool>& interrupted_;
  std::string kind_;
  std::string job_id_;
  std::optional<PendingPrompt> prompt_;
  bool console_closed_ = false;
  std::uint64_t reconnects_seen_ = 0;
  int result_ = kJobFailed;
};

int JobFollower::run() {
  // A daemon that states the newest event's number lets the stream start
  // exactly there; otherwise the stream's default (only new events) does,
  // since the stream is open before the job starts.
  const json status = daemon_.get("/status");
  std::optional<std::uint64_t> after;
  if (const auto last = number_field(status, "last_event"))
    after = static_cast<std::uint64_t>(*last);
  EventStream stream(daemon_.endpoint(), after, options_.reconnect_for);
  if (!stream.wait_connected(options_.stream_timeout)) {
    errors_ << "horizon: " << stream.failure().value_or("no event stream") << "\n";
    return kJobFailed;
  }
  if (interrupted_)
    return kJobInterrupted;
  const json started = daemon_.post(start_path(request_), start_body(request_));
  job_id_ = string_field(started, "id");
  if (job_id_.empty())
    job_id_ = request_.session_id;
  display_.line(kind_ + " " + job_id_ + " started");
  while (true) {
    if (interrupted_)
      return cancel_job(stream);
    const bool asking = prompt_ && !prompt_->answered && !options_.assume_yes && !console_closed_;
    if (const auto event = stream.next(asking ? 0ms : kTick)) {
      if (handle(*event))
        return result_;
      continue;
    }
    if (stream.reconnects() != reconnects_seen_) {
      reconnects_seen_ = stream.reconnects();
      if (const auto ended = check_job_after_reconnect())
        return *ended;
    }
    if (const auto why = stream.failure()) {
      display_.line("");
      errors_ << "horizon: " << *why;
      // A session survives its daemon (the store marks it interrupted on start-up).
      if (request_.kind != JobKind::Calibration)
        errors_ << "; once horizond runs again, `horizon resume " << job_id_
                << "` captures what is missing";
      errors_ << "\n";
      return kJobFailed;
    }
    if (asking)
      ask_console();
  }
}

bool JobFollower::handle(const ServerEvent& event) {
  const json& data = event.data;
  if (event.type == "progress" && ours(data)) {
    std::string step = string_field(data, "step");
    if (step.empty())
      step = string_field(data, "lamp");
    const auto done = number_field(data, "images_done");
    const auto total = number_field(data, "images_total");
    if (done && total && *total > 0) {
      step += " (" + std::to_string(std::lround(*done)) + "/" +
              std::to_string(std::lround(*total)) + " images)";
    }
    display_.progress(step, number_field(data, "fraction").value_or(0.0));
  } else if (event.type == "prompt") {
    on_prompt(data);
  } else if (event.type == "prompt_closed") {
    const auto id = number_field(data, "id");
    if (prompt_ && id && static_cast<std::uint64_t>(*id) == prompt_->id) {
      const std::string outcome = string_field(data, "outcome");
      if (!prompt_->answered || outcome != "continue")
        display_.line("prompt closed: " + outcome);
      prompt_.reset();
    }
  } else if (event.type == "warning") {
    display_.line("warning: " + string_field(data, "message"));
  } else if (event.type == "fault") {
    display_.line("fault: " + string_field(data, "message"));
  } else if (event.type == "job_done" && ours(data)) {
    result_ = finish(data);
    return true;
  }
  return false;
}

void JobFollower::wait_until_idle(EventStream& stream) {
  const auto deadline = std::chrono::steady_clock::now() + kIdleWait;
  while (std::chrono::steady_clock::now() < deadline && !stream.failure()) {
    const auto event = stream.next(kTick);
    if (event && event->type == "state" && string_field(event->data, "state") == "idle")
      return;
  }
}

void JobFollower::on_prompt(const json& data) {
  prompt_ = PendingPrompt{static_cast<std::uint64_t>(number_field(data, "id").value_or(0)),
                          string_field(data, "message")};
  display_.line(prompt_->message);
  if (options_.assume_yes) {
    display_.line("  continuing (--yes)");
    answer_prompt();
  } else if (!console_closed_) {
    display_.line("  press Enter when ready (Ctrl-C cancels the job)");
  }
}

void JobFollower::answer_prompt() {
  prompt_->answered = true;
  try {
    daemon_.post("/continue", json{{"prompt_id", prompt_->id}});
  } catch (const ApiFailure& refusal) {
    // Answered already at the bench (its button) or in a browser: nothing to do.
    if (refusal.code() != "no_prompt")
      display_.line("could not answer: " + std::string(refusal.what()));
  }
}

void JobFollower::ask_console() {
  switch (console_.wait(kTick)) {
    case OperatorConsole::Answer::Continue:
      answer_prompt();
      break;
    case OperatorConsole::Answer::Closed:
      console_closed_ = true;
      display_.line(
          "  no terminal to answer from: press the bench's continue button (Ctrl-C cancels)");
      break;
    case OperatorConsole::Answer::Nothing:
      break;
  }
}

int JobFollower::finish(const json& data) {
  display_.line("");
  const JobEnd end{request_.kind, job_id_, string_field(data, "state"),
                   data.is_object() && data.contains("failure") ? data["failure"] : json()};
  return report_job_end(daemon_, end, out_, errors_);
}

// After the stream was reopened: the daemon may have restarted (its events
// numbered afresh, the job gone) or the job_done may have fallen out of its
// history. /status says whether the job still runs or how it ended.
std::optional<int> JobFollower::check_job_after_reconnect() {
  const json status = daemon_.get("/status");
  const json& sequencer =
      status.is_object() && status.contains("sequencer") ? status["sequencer"] : status;
  if (ours(sequencer))
    return std::nullopt;
  const json last =
      sequencer.is_object() && sequencer.contains("last_job") ? sequencer["last_job"] : json();
  if (ours(last))
    return finish(last);
  display_.line("");
  errors_ << "horizon: horizond no longer runs " << kind_ << " " << job_id_
          << " (was it restarted?): see `horizon sessions`; an interrupted session is finished "
             "with `horizon resume "
          << job_id_ << "`\n";
  return kJobFailed;
}

int JobFollower::cancel_job(EventStream& stream) {
  display_.line("");
  if (job_id_.empty())
    return kJobInterrupted;
  errors_ << "horizon: interrupted: cancelling " << kind_ << " " << job_id_
          << " (horizond switches every lamp off)\n";
  try {
    daemon_.post("/cancel");
  } catch (const ClientError& error) {
    errors_ << "horizon: the cancel failed: " << error.what()
            << "; if a lamp stays on, run `horizond --all-off --config RIG.json`\n";
    return kJobInterrupted;
  }
  const auto deadline = std::chrono::steady_clock::now() + options_.cancel_wait;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto event = stream.next(kTick);
    if (!event) {
      if (stream.failure())
        break;
      continue;
    }
    if (event->type == "job_done" && ours(event->data)) {
      finish(event->data);
      wait_until_idle(stream);
      return kJobInterrupted;
    }
  }
  errors_ << "horizon: asked horizond to cancel; see `horizon status`\n";
  return kJobInterrupted;
}

}  // namespace

int run_job(DaemonClient& daemon, const JobRequest& request, const JobOptions& options,
            JobDisplay& display, OperatorConsole& console, std::ostream& out, std::ostream& errors,
            const std::atomic<bool>& interrupted) {
  try {
    return JobFollower(daemon, request, options, display, console, out, errors, interrupted).run();
  } catch (const ClientError& error) {
    display.line("");
    errors << "horizon: " << error.what() << "\n";
    return kJobFailed;
  }
}

}  // namespace horizon::client
