#pragma once

// The sequencer's insides, shared by its source files: the worker thread and
// its one job slot, the status the API reads, and the events it publishes.
// Locking: `mutex` guards the status and the job slot only; nothing holds it
// across a lamp, a frame, a store write or the pipeline, so status() never
// waits for the bench.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <stop_token>
#include <string>
#include <thread>

#include "horizon/daemon/sequencer.hpp"

namespace horizon::daemon {

// A job that ended for a reason of the sequencer's own rather than the
// camera's, the relays' or the store's: "calibration_check_failed",
// "pipeline_failed", "prompt_timed_out", "cancelled".
class JobFailure : public std::runtime_error {
 public:
  JobFailure(std::string code, const std::string& message,
             nlohmann::json checks = nlohmann::json::object())
      : std::runtime_error(message), code_(std::move(code)), checks_(std::move(checks)) {}
  const std::string& code() const { return code_; }
  // What a failed calibration measured, kept with the failed set.
  const nlohmann::json& checks() const { return checks_; }

 private:
  std::string code_;
  nlohmann::json checks_;
};

// Every lamp off; a guard fault on the way is logged, never thrown.
void all_lamps_off(drivers::LampGuard& guard) noexcept;

struct QueuedJob {
  JobKind kind = JobKind::Capture;
  std::string id;
  std::stop_token stop;
};

// What a job reports as it goes: the moving part of SequencerStatus. The
// count of images done is not in it: only the store's writer moves it, once
// an image is durable (SequencerCore::image_stored), so no status or event
// ever counts an image a crash could still lose.
struct JobProgress {
  std::string state;  // "waiting_for_operator", "capturing", "processing"
  std::string step;
  std::string lamp;
  // While processing: how far the pipeline is, 0..1 (the images are done).
  std::optional<double> pipeline_fraction;
};

// The decoded images of the current calibration, kept by the worker so a
// capture does not read and decode them again from the session folder (they
// are the same files, linked or copied there).
struct KeptCalibration {
  std::string id;
  std::map<std::string, cv::Mat> white;  // by lamp
  cv::Mat checkerboard;
};

// Sequencer::Impl, under a name the jobs' files can use (Impl is private).
class SequencerCore {
 public:
  SequencerCore(SequencerParts parts_in, SequencerSettings settings_in, TargetPlacer placer_in,
                std::function<void()> heartbeat_in);

  // ---- the API's side (any thread) ----------------------------------------
  // Claims the job slot for a job about to be created in the store: throws
  // SequencerRefusal("busy") when a job is claimed, queued or running.
  std::stop_token reserve();
  // Gives the slot back when the store refused the job.
  void release();
  // Hands a created job to the worker.
  void queue(QueuedJob job);
  bool cancel();
  SequencerStatus status() const;
  bool wait_idle(std::chrono::milliseconds timeout) const;

  // ---- the worker's side --------------------------------------------------
  void run(std::stop_token stop);
  // Calls the heartbeat when it is due (at most every heartbeat_interval / 4).
  void beat();
  void report(const JobProgress& progress);
  // A job's plan: `total` images, taking `share` of its fraction (the
  // pipeline the rest); none of them done yet.
  void plan_images(int total, double share);
  // One more image is durable in the store (called on the writer's thread).
  void image_stored();
  void warn(const std::string& message);

  SequencerParts parts;
  SequencerSettings settings;
  TargetPlacer placer;
  std::function<void()> heartbeat;
  // Only the worker thread touches it.
  std::optional<KeptCalibration> calibration_images;

 private:
  void run_job(const QueuedJob& job);
  void end(const QueuedJob& job, const std::string& state, const std::optional<Failure>& failure,
           const std::string& lamp);
  void publish_state(const SequencerStatus& status);
  void publish_progress(const SequencerStatus& status);
  std::chrono::milliseconds idle_wake() const;

  mutable std::mutex mutex_;
  mutable std::condition_variable_any changed_;
  // Guarded by mutex_, as everything below but the worker.
  SequencerStatus status_;
  double image_share_ = 1.0;  // of the job's fraction that its images take
  bool claimed_ = false;      // from reserve() until the job has ended
  bool ending_ = false;       // the job published job_done and is freeing the slot
  std::optional<QueuedJob> queued_;
  std::stop_source job_stop_;
  std::chrono::steady_clock::time_point last_beat_{};
  std::jthread worker_;  // last: it starts once everything above exists
};

struct Sequencer::Impl final : SequencerCore {
  using SequencerCore::SequencerCore;
};

}  // namespace horizon::daemon
