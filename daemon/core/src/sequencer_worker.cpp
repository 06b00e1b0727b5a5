// The sequencer's thread: one job slot, the heartbeat while idle, and the end
// of every job (lamps off, the failure recorded in the store, the events).

#include <spdlog/spdlog.h>

#include "horizon/daemon/store/store_error.hpp"
#include "sequencer_impl.hpp"
#include "sequencer_job.hpp"

namespace horizon::daemon {

namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

void all_lamps_off(drivers::LampGuard& guard) noexcept {
  try {
    guard.all_off();
  } catch (const std::exception& error) {
    // The guard switched what it could; the fault it rethrows is already logged.
    spdlog::warn("sequencer: all lamps off: {}", error.what());
  } catch (...) {  // NOLINT(bugprone-empty-catch)
  }
}

SequencerCore::SequencerCore(SequencerParts parts_in, SequencerSettings settings_in,
                             TargetPlacer placer_in, std::function<void()> heartbeat_in)
    : parts(parts_in),
      settings(std::move(settings_in)),
      placer(std::move(placer_in)),
      heartbeat(std::move(heartbeat_in)) {
  worker_ = std::jthread([this](std::stop_token stop) { run(stop); });
}

std::stop_token SequencerCore::reserve() {
  std::unique_lock lock(mutex_);
  // A job that already published its end frees the slot within microseconds.
  changed_.wait_for(lock, std::chrono::seconds(1), [&] { return !(claimed_ && ending_); });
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

namespace {

double image_fraction(const SequencerStatus& status, double share) {
  return status.images_total > 0
             ? share * status.images_done / static_cast<double>(status.images_total)
             : 0.0;
}

}  // namespace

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
    status_.fraction = progress.pipeline_fraction
                           ? image_share_ + (1.0 - image_share_) * *progress.pipeline_fraction
                           : image_fraction(status_, image_share_);
    now = status_;
  }
  if (state_changed) {
    publish_state(now);
  }
  publish_progress(now);
  beat();
}

void SequencerCore::plan_images(int total, double share) {
  const std::lock_guard lock(mutex_);
  status_.images_done = 0;
  status_.images_total = total;
  image_share_ = share;
}

void SequencerCore::image_stored() {
  SequencerStatus now;
  {
    const std::lock_guard lock(mutex_);
    ++status_.images_done;
    status_.fraction = std::max(status_.fraction, image_fraction(status_, image_share_));
    now = status_;
  }
  publish_progress(now);
}

void SequencerCore::publish_progress(const SequencerStatus& status) {
  parts.events.publish("progress", {{"job", status.job ? nlohmann::json(job_kind_name(*status.job))
                                                       : nlohmann::json(nullptr)},
                                    {"id", status.job_id},
                                    {"step", status.step},
                                    {"lamp", status.lamp},
                                    {"images_done", status.images_done},
                                    {"images_total", status.images_total},
                                    {"fraction", status.fraction}});
}

void SequencerCore::warn(const std::string& message) {
  spdlog::warn("sequencer: {}", message);
  parts.events.publish("warning", {{"message", message}});
}

}  // namespace horizon::daemon
