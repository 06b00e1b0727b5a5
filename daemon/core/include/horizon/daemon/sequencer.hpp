#pragma once

// The acquisition sequencer: the state machine that turns the lamp guard, the
// camera, the session store and the pipeline into calibrations and captures.
// One job at a time runs on the sequencer's own thread; the API's workers
// start jobs, answer prompts, cancel and read the status, and never wait for
// a lamp or a frame. Testable without the HTTP layer (tests/daemon).
//
//   calibration: prompt "place the white reference" -> dark -> one image per
//                lamp -> prompt "place the checkerboard" -> checkerboard ->
//                checks (board found, every lamp lights the reference, no
//                saturation) -> stored and made current
//   capture:     needs a complete current calibration; prompt "place the
//                target" -> dark -> one image per lamp -> the pipeline in
//                process (images in memory) -> maps folder -> relit preview
//   resume:      an interrupted or failed session: prompt "place the target"
//                again -> exactly the images still missing -> pipeline -> maps
//
// Every failure ends the job with a stable code (CaptureFault's, the store's,
// or "pipeline_failed", "calibration_check_failed", "prompt_timed_out"), all
// lamps off and the session (or set) marked failed; a cancel leaves a session
// `interrupted` (resumable) and a calibration `failed` with code "cancelled".

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <stop_token>
#include <string>
#include <thread>

#include "horizon/config/rig_config.hpp"
#include "horizon/daemon/event_bus.hpp"
#include "horizon/daemon/lamp_capture.hpp"
#include "horizon/daemon/lamp_ledger.hpp"
#include "horizon/daemon/operator_prompts.hpp"
#include "horizon/daemon/store/records.hpp"
#include "horizon/daemon/store/session_store.hpp"
#include "horizon/drivers/camera.hpp"
#include "horizon/drivers/lamp_guard.hpp"
#include "horizon/pipeline/runner.hpp"

namespace horizon::daemon {

// The light of the relit preview written beside the maps (a novel light: not
// one of the captured lamps).
struct PreviewLight {
  double azimuth_deg = 22.5;
  double elevation_deg = 30.0;
};

struct SequencerSettings {
  LampCaptureSettings capture;
  // How long a prompt waits for the operator before the job fails with
  // "prompt_timed_out" (lamps are off while it waits).
  std::chrono::milliseconds prompt_timeout{std::chrono::minutes(30)};
  // The lamp lit for the checkerboard image.
  std::string checkerboard_lamp = "N";
  // A calibration older than this still works but status and every capture
  // warn that it should be redone.
  std::chrono::seconds calibration_warn_age{std::chrono::hours(24 * 7)};
  PreviewLight preview;
  pipeline::PipelineParams pipeline;
  // The sequencer thread calls the heartbeat at least this often in every
  // state (idle, prompting, capturing, processing), for systemd's watchdog.
  std::chrono::milliseconds heartbeat_interval{std::chrono::seconds(5)};
};

// The rig's capture settings (LampCaptureSettings, prompt timeout, ...).
SequencerSettings sequencer_settings(const config::RigConfig& rig);

// A request the sequencer refuses before any job starts. `code` is stable:
// "busy" (a job runs), "no_calibration", "calibration_incomplete",
// "calibration_unreadable", "calibration_damaged" (the current set),
// "not_resumable", "session_unreadable", "session_damaged", "locked_out" (the
// lamp guard's lock-out: no lamp may go on), plus the store's codes passed
// through: a StoreError of the store step becomes a SequencerRefusal with its
// code_name() ("not_found", "invalid_id", "disk_full", ...).
class SequencerRefusal : public std::runtime_error {
 public:
  SequencerRefusal(std::string code, const std::string& message)
      : std::runtime_error(message), code_(std::move(code)) {}
  const std::string& code() const { return code_; }

 private:
  std::string code_;
};

enum class JobKind { Calibration, Capture, Resume };
const char* job_kind_name(JobKind kind);  // "calibration", "capture", "resume"

// What the sequencer is doing, for GET /status and STATUS= of sd_notify.
struct SequencerStatus {
  // "idle", "waiting_for_operator", "capturing", "processing", "cancelling"
  std::string state = "idle";
  std::optional<JobKind> job;
  std::string job_id;  // the calibration or session id
  // For a person: "white reference under lamp NE", "pipeline: shadows", ...
  std::string step;
  std::string lamp;     // the lamp being captured, "" otherwise
  int images_done = 0;  // stored durably (fsynced, renamed, in the manifest)
  int images_total = 0;
  double fraction = 0.0;  // of the whole job, 0..1
  std::optional<Prompt> prompt;
  // The last job that ended: its kind, id, final state and failure if any.
  struct LastJob {
    JobKind kind;
    std::string id;
    std::string state;  // "complete", "failed", "interrupted"
    std::optional<Failure> failure;
  };
  std::optional<LastJob> last_job;
};

nlohmann::json to_json(const SequencerStatus& status);

// Called on the sequencer thread when a prompt was answered with "continue",
// before the next image is taken. The sim bench places its targets here
// ("place_white_reference", "place_checkerboard", "place_target"); real rigs
// leave it empty.
using TargetPlacer = std::function<void(const std::string& prompt_kind)>;

struct SequencerParts {
  const config::RigConfig& rig;
  drivers::LampGuard& guard;
  drivers::Camera& camera;
  SessionStore& store;
  LampLedger& ledger;
  EventBus& events;
  OperatorPrompts& prompts;
};

class Sequencer {
 public:
  Sequencer(SequencerParts parts, SequencerSettings settings, TargetPlacer placer = {},
            std::function<void()> heartbeat = {});
  // Cancels a running job (lamps off), then joins the thread.
  ~Sequencer();
  Sequencer(const Sequencer&) = delete;
  Sequencer& operator=(const Sequencer&) = delete;

  // Each creates the calibration set or session in the store (so the id is
  // known and the free space checked) and queues the job; SequencerRefusal
  // when a job runs or the request cannot start. Returns the id.
  std::string start_calibration(const std::string& name);
  std::string start_capture(const std::string& name);
  std::string resume(const std::string& session_id);

  // Stops the running job: requests the stop, then switches every lamp off
  // at once from the caller's thread (not waiting for the job to notice), so
  // the lamps are off within milliseconds even while a frame is being taken.
  // False when no job was running.
  bool cancel();
  // Answers the pending prompt (see OperatorPrompts::answer).
  bool answer_prompt(std::optional<std::uint64_t> prompt_id = std::nullopt);

  SequencerStatus status() const;
  // Blocks until no job runs or `timeout` passes; true when idle (tests, shutdown).
  bool wait_idle(std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace horizon::daemon
