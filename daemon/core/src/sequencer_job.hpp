#pragma once

// What a job sees of the sequencer: the rig's parts, its stop token, and the
// steps every job repeats (a prompt and the placing of a target, the dark
// frame, one image under one lamp after its cooling wait), each reporting its
// progress and keeping the heartbeat going.

#include <map>
#include <opencv2/core.hpp>
#include <string>

#include "sequencer_image_writer.hpp"
#include "sequencer_impl.hpp"

namespace horizon::daemon {

class JobContext {
 public:
  JobContext(SequencerCore& impl, const QueuedJob& job);

  const config::RigConfig& rig() const { return impl_.parts.rig; }
  SessionStore& store() const { return impl_.parts.store; }
  const SequencerSettings& settings() const { return impl_.settings; }
  const std::string& id() const { return id_; }
  JobKind kind() const { return kind_; }
  std::stop_token stop() const { return stop_; }
  // Throws JobFailure("cancelled") once the stop was requested.
  void throw_if_cancelled() const;

  // Asks the operator, then lets the placer put the target down. Throws
  // JobFailure "prompt_timed_out" or "cancelled".
  void prompt(const std::string& kind, const std::string& message);
  // The counts of progress events: images_done of images_total, and the part
  // of the job's fraction the images take (the rest is the pipeline's). An
  // image counts as done once the store has it durably, not when it is taken.
  void plan_images(int total, double share_of_job);
  CapturedImage dark(const std::string& step);
  // Waits for the lamp's duty-cycle budget first (cancellable, reported).
  CapturedImage under_lamp(const std::string& lamp, const CapturedImage& dark,
                           const std::string& step);
  // Hands the image to the store (on the writer's thread, see ImageWriter)
  // with its details; it counts as done when the write returns. Rethrows an
  // earlier write's failure.
  void store_image(const ImageSlot& slot, const CapturedImage& image);
  // Waits for every image handed to the store; rethrows a write's failure.
  void drain_writes() { writer_.drain(); }
  std::optional<std::chrono::steady_clock::time_point> write_failed_at() {
    return writer_.failed_at();
  }
  // The pipeline's progress callback: a stage and its fraction of the pipeline.
  void pipeline_progress(const std::string& stage, double fraction);
  void warn(const std::string& message) { impl_.warn(message); }
  std::optional<KeptCalibration>& calibration_images() { return impl_.calibration_images; }
  // The lamp being captured ("" between lamps), for the fault event.
  const std::string& lamp() const { return lamp_; }

 private:
  void report(const std::string& state, const std::string& step);
  void wait_for_cooling(const std::string& lamp);
  void wait_sliced(std::chrono::steady_clock::time_point until);

  SequencerCore& impl_;
  JobKind kind_;
  std::string id_;
  std::stop_token stop_;
  LampCapture capture_;
  int images_taken_ = 0;  // handed to the writer; the core counts those stored
  int images_total_ = 0;
  std::string lamp_;
  ImageWriter writer_;  // last: it finishes its writes before the rest goes
};

// The jobs, run on the worker thread. Each returns normally only when the
// calibration or session is complete in the store, and throws CaptureFault,
// StoreError, JobFailure (or anything else: a bug) otherwise; the worker
// records the failure.
void run_calibration(JobContext& job);
void run_capture(JobContext& job);
void run_resume(JobContext& job);

// The images of a session as the pipeline takes them, in standard order.
struct CapturedSet {
  std::map<std::string, cv::Mat> target;  // by lamp
  cv::Mat dark;
};

// Runs the pipeline on the session's images (`captured` in memory, the rest
// read back from its folder), writes the maps and the relit preview into its
// maps folder (staged, then renamed) and completes the session. Throws
// JobFailure "pipeline_failed".
void process_session(JobContext& job, CapturedSet captured);

// The session manifest of the rig (lamps, camera, board), as session.json
// holds it: what tools::synthetic_manifest gives for the same sim rig.
pipeline::SessionManifest session_manifest_of(const config::RigConfig& rig);

// Lamp names in the standard order (N .. NW) that the rig has.
std::vector<std::string> standard_lamps(const config::RigConfig& rig);

// {captured_at, mean, saturated_fraction, attempts, frames_dropped}: what
// the store keeps beside an image.
nlohmann::json image_details(const CapturedImage& image);

}  // namespace horizon::daemon
