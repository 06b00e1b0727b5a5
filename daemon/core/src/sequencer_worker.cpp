// The sequencer's thread: one job slot, the heartbeat while idle, and the end
// of every job (lamps off, the failure recorded in the store, the events).

#include <spdlog/spdlog.h>

#include "horizon/daemon/store/store_error.hpp"
#include "sequencer_impl.hpp"
#include "sequencer_job.hpp"

namespace horizon::daemon {

namespace {

using Clock = std::chrono::steady_clock;

void all_lamps_off(drivers::LampGuard& guard) noexcept {
  try {
    guard.all_off();
  } catch (const std::exception& error) {
    // The guard switched what it could; the fault it rethrows is already logged.
    spdlog::warn("sequencer: all lamps off: {}", error.what());
  } catch (...) {  // NOLINT(bugprone-empty-catch)
  }
}

// The API documents "disk_full" for a full disk and "store_failed" for every
// other way the store refused an image mid-job.
std::string failure_code_of(const StoreError& error) {
  return error.code() == StoreErrorCode::DiskFull ? "disk_full" : "store_failed";
}

nlohmann::json failure_json(const std::optional<Failure>& failure) {
  if (!failure) {
    return nullptr;
  }
  return {{"code", failure->code}, {"message", failure->message}};
}

struct JobEnding {
  std::optional<Failure> failure;
  nlohmann::json checks = nlohmann::json::object();
};

template <typename Job>
JobEnding run_catching(Job&& job) {
  JobEnding ending;
  try {
    job();
  } catch (const CaptureFault& fault) {
    ending.failure = Failure{fault.code(), fault.what()};
  } catch (const JobFailure& failure) {
    ending.failure = Failure{failure.code(), failure.what()};
    ending.checks = failure.checks();
  } catch (const StoreError& error) {
    ending.failure = Failure{failure_code_of(error), error.what()};
  } catch (const std::exception& error) {
    ending.failure = Failure{"internal", std::string("the sequencer failed: ") + error.what()};
  }
  return ending;
}

}  // namespace

SequencerCore::SequencerCore(SequencerParts parts_in, SequencerSettings settings_in,
                             TargetPlacer placer_in, std::function<void()> heartbeat_in)
    : parts(parts_in),
      settings(std::move(settings_in)),
      placer(std::move(placer_in)),
      heartbeat(std::move(heartbeat_in)) {
  worker_ = std::jthread([this](std::stop_token stop) { run(stop); });
}

std::stop_token SequencerCore::reserve() {
  const std::lock_guard lock(mutex_);
  if (claimed_) {
    const std::string what = status_.job
                                 ? std::string(job_kind_name(*status_.job)) + " " + status_.job_id
                                 : std::string("another job");
    throw SequencerRefusal(
        "busy", "the bench is busy with " + what + "; wait for it to finish or cancel it");
  }
  claimed_ = true;
  job_stop_ = std::stop_source();
  return job_stop_.get_token();
}

void SequencerCore::release() {
  {
    const std::lock_guard lock(mutex_);
    claimed_ = false;
  }
  changed_.notify_all();
}

void SequencerCore::queue(QueuedJob job) {
  {
    const std::lock_guard lock(mutex_);
    status_.job = job.kind;
    status_.job_id = job.id;
    if (!job_stop_.stop_requested()) {
      status_.state = "capturing";
      status_.step = "starting";
    }
    queued_ = std::move(job);
  }
  changed_.notify_all();
}

bool SequencerCore::cancel() {
  SequencerStatus now;
  {
    const std::lock_guard lock(mutex_);
    if (!claimed_) {
      return false;
    }
    job_stop_.request_stop();
    status_.state = "cancelling";
    now = status_;
  }
  // At once, from this thread: the job may be inside a frame for a while yet.
  all_lamps_off(parts.guard);
  publish_state(now);
  return true;
}

SequencerStatus SequencerCore::status() const {
  SequencerStatus now;
  {
    const std::lock_guard lock(mutex_);
    now = status_;
  }
  now.prompt = parts.prompts.pending();
  return now;
}

bool SequencerCore::wait_idle(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return !claimed_; });
}

std::chrono::milliseconds SequencerCore::idle_wake() const {
  return std::max(std::chrono::milliseconds(1), settings.heartbeat_interval / 2);
}

void SequencerCore::beat() {
  if (!heartbeat) {
    return;
  }
  const Clock::time_point now = Clock::now();
  if (last_beat_ != Clock::time_point{} && now - last_beat_ < settings.heartbeat_interval / 4) {
    return;
  }
  last_beat_ = now;
  heartbeat();
}

void SequencerCore::run(std::stop_token stop) {
  beat();
  for (;;) {
    std::optional<QueuedJob> job;
    {
      std::unique_lock lock(mutex_);
      changed_.wait_for(lock, stop, idle_wake(), [&] { return queued_.has_value(); });
      if (queued_) {
        job = std::move(queued_);
        queued_.reset();
      } else if (stop.stop_requested()) {
        return;
      }
    }
    beat();
    if (job) {
      // A job queued as the daemon stops still runs: it sees its cancel at
      // once and leaves its session interrupted rather than `capturing`.
      run_job(*job);
    }
  }
}

void SequencerCore::publish_state(const SequencerStatus& status) {
  parts.events.publish("state", {{"state", status.state},
                                 {"job", status.job ? nlohmann::json(job_kind_name(*status.job))
                                                    : nlohmann::json(nullptr)},
                                 {"id", status.job_id}});
}

void SequencerCore::report(const JobProgress& progress) {
  SequencerStatus now;
  bool state_changed = false;
  {
    const std::lock_guard lock(mutex_);
    const std::string state = job_stop_.stop_requested() ? "cancelling" : progress.state;
    state_changed = status_.state != state;
    status_.state = state;
    status_.step = progress.step;
    status_.lamp = progress.lamp;
    status_.images_done = progress.images_done;
    status_.images_total = progress.images_total;
    status_.fraction = progress.fraction;
    now = status_;
  }
  if (state_changed) {
    publish_state(now);
  }
  parts.events.publish("progress", {{"job", now.job ? nlohmann::json(job_kind_name(*now.job))
                                                    : nlohmann::json(nullptr)},
                                    {"id", now.job_id},
                                    {"step", now.step},
                                    {"lamp", now.lamp},
                                    {"images_done", now.images_done},
                                    {"images_total", now.images_total},
                                    {"fraction", now.fraction}});
  beat();
}

void SequencerCore::warn(const std::string& message) {
  spdlog::warn("sequencer: {}", message);
  parts.events.publish("warning", {{"message", message}});
}

void SequencerCore::run_job(const QueuedJob& job) {
  JobContext context(*this, job);
  JobEnding ending = run_catching([&] {
    for (const std::string& warning : parts.ledger.warnings()) {
      warn(warning);
    }
    context.throw_if_cancelled();
    switch (job.kind) {
      case JobKind::Calibration:
        run_calibration(context);
        break;
      case JobKind::Capture:
        run_capture(context);
        break;
      case JobKind::Resume:
        run_resume(context);
        break;
    }
  });
  all_lamps_off(parts.guard);
  if (ending.failure && job.stop.stop_requested()) {
    // Whatever the job met on its way out, the operator's cancel is the cause.
    ending.failure = Failure{"cancelled", "cancelled by the operator; every lamp is off"};
  }
  std::string state = kComplete;
  if (ending.failure) {
    const bool interrupt = ending.failure->code == "cancelled" && job.kind != JobKind::Calibration;
    state = interrupt ? kInterrupted : kFailed;
    try {
      if (job.kind == JobKind::Calibration) {
        parts.store.fail_calibration(job.id, *ending.failure, ending.checks);
      } else if (interrupt) {
        parts.store.interrupt_session(job.id);
      } else {
        parts.store.fail_session(job.id, *ending.failure);
      }
    } catch (const std::exception& error) {
      spdlog::error("sequencer: could not record the end of {} {}: {}", job_kind_name(job.kind),
                    job.id, error.what());
    }
  }
  end(job, state, ending.failure, context.lamp());
}

void SequencerCore::end(const QueuedJob& job, const std::string& state,
                        const std::optional<Failure>& failure, const std::string& lamp) {
  if (failure && failure->code != "cancelled") {
    spdlog::error("sequencer: {} {} failed ({}): {}", job_kind_name(job.kind), job.id,
                  failure->code, failure->message);
    parts.events.publish("fault",
                         {{"code", failure->code}, {"message", failure->message}, {"lamp", lamp}});
  }
  // Published before the slot is free, so whoever saw the job idle (wait_idle)
  // has its job_done event too.
  parts.events.publish("job_done", {{"job", job_kind_name(job.kind)},
                                    {"id", job.id},
                                    {"state", state},
                                    {"failure", failure_json(failure)}});
  SequencerStatus now;
  {
    const std::lock_guard lock(mutex_);
    SequencerStatus idle;
    idle.last_job = SequencerStatus::LastJob{job.kind, job.id, state, failure};
    status_ = idle;
    claimed_ = false;
    now = status_;
  }
  changed_.notify_all();
  publish_state(now);
}

}  // namespace horizon::daemon
