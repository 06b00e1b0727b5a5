// The sequencer's public face: starting jobs (the store step runs on the
// caller's thread, so refusals are immediate), cancel, prompts and status.

#include "horizon/daemon/sequencer.hpp"

#include "horizon/daemon/store/store_error.hpp"
#include "sequencer_impl.hpp"
#include "sequencer_job.hpp"

namespace horizon::daemon {

namespace {

// A store refusal before a job starts, as the sequencer's refusal with the
// store's code (so the API maps one exception type onto its error bodies).
[[noreturn]] void refuse_with(const StoreError& error) {
  throw SequencerRefusal(std::string(code_name(error.code())), error.what());
}

// Reserves the one job slot, runs the store step on the caller's thread (it
// names the job's id, or refuses) and queues the job; a refusal frees the slot.
template <class StoreStep>
std::string start_job(SequencerCore& core, JobKind kind, StoreStep store_step) {
  // Refused before the store step, so a job that could light no lamp leaves
  // no session or calibration set behind.
  if (const std::optional<std::string> reason = core.parts.guard.locked_out()) {
    throw SequencerRefusal("locked_out", *reason);
  }
  const std::stop_token stop = core.reserve();
  std::string id;
  try {
    id = store_step();
  } catch (const StoreError& error) {
    core.release();
    refuse_with(error);
  } catch (...) {
    core.release();
    throw;
  }
  core.queue({kind, id, stop});
  return id;
}

nlohmann::json failure_json(const std::optional<Failure>& failure) {
  if (!failure) {
    return nullptr;
  }
  return {{"code", failure->code}, {"message", failure->message}};
}

}  // namespace

const char* job_kind_name(JobKind kind) {
  switch (kind) {
    case JobKind::Calibration:
      return "calibration";
    case JobKind::Capture:
      return "capture";
    case JobKind::Resume:
      return "resume";
  }
  return "unknown";
}

nlohmann::json to_json(const SequencerStatus& status) {
  nlohmann::json out = {{"state", status.state},
                        {"job", status.job ? nlohmann::json(job_kind_name(*status.job)) : nullptr},
                        {"id", status.job_id},
                        {"step", status.step},
                        {"lamp", status.lamp},
                        {"images_done", status.images_done},
                        {"images_total", status.images_total},
                        {"fraction", status.fraction},
                        {"prompt", nullptr},
                        {"last_job", nullptr}};
  if (status.prompt) {
    out["prompt"] = {{"id", status.prompt->id},
                     {"kind", status.prompt->kind},
                     {"message", status.prompt->message}};
  }
  if (status.last_job) {
    const SequencerStatus::LastJob& last = *status.last_job;
    out["last_job"] = {{"job", job_kind_name(last.kind)},
                       {"id", last.id},
                       {"state", last.state},
                       {"failure", failure_json(last.failure)}};
  }
  return out;
}

Sequencer::Sequencer(SequencerParts parts, SequencerSettings settings, TargetPlacer placer,
                     std::function<void()> heartbeat)
    : impl_(std::make_unique<Impl>(parts, std::move(settings), std::move(placer),
                                   std::move(heartbeat))) {}

Sequencer::~Sequencer() {
  drivers::LampGuard& guard = impl_->parts.guard;
  impl_->cancel();
  // Impl's jthread is stopped and joined by its own destructor, after the job
  // that saw the cancel has ended.
  impl_.reset();
  try {
    guard.all_off();  // for a lamp a bug might have left on; the job switched them off
  } catch (...) {     // NOLINT(bugprone-empty-catch): the guard has logged it
  }
}

std::string Sequencer::start_calibration(const std::string& name) {
  return start_job(*impl_, JobKind::Calibration, [&] {
    NewCalibration request;
    request.name = name;
    request.lamps.clear();
    for (const config::Lamp& lamp : impl_->parts.rig.lamps) {
      request.lamps.push_back(lamp.name);
    }
    const drivers::CameraSettings camera = impl_->parts.camera.settings();
    request.frame_size = cv::Size(camera.width, camera.height);
    const config::CheckerboardConfig& board = impl_->parts.rig.capture.checkerboard;
    request.details = {{"camera",
                        {{"exposure_us", impl_->parts.rig.camera.exposure_us},
                         {"gain", impl_->parts.rig.camera.gain},
                         {"width", camera.width},
                         {"height", camera.height}}},
                       {"checkerboard",
                        {{"inner_corners", {board.inner_cols, board.inner_rows}},
                         {"square_mm", board.square_mm},
                         {"lamp", impl_->settings.checkerboard_lamp}}}};
    return impl_->parts.store.create_calibration(request).id;
  });
}

std::string Sequencer::start_capture(const std::string& name) {
  return start_job(*impl_, JobKind::Capture, [&] {
    const std::optional<CalibrationInfo> calibration = impl_->parts.store.current_calibration();
    if (!calibration) {
      throw SequencerRefusal("no_calibration",
                             "there is no calibration yet: run a calibration (horizon calibrate) "
                             "before the first capture");
    }
    if (calibration->state == kUnreadable || calibration->state == kDamaged) {
      throw SequencerRefusal("calibration_" + calibration->state,
                             "calibration " + calibration->id + " is " + calibration->state + ": " +
                                 calibration->problem +
                                 "; run a new calibration (horizon calibrate)");
    }
    if (calibration->state != kComplete) {
      throw SequencerRefusal("calibration_incomplete", "calibration " + calibration->id + " is " +
                                                           calibration->state +
                                                           ", not complete: run a new calibration");
    }
    NewSession request;
    request.name = name;
    request.manifest = session_manifest_of(impl_->parts.rig);
    request.capture_dark = true;
    request.frame_size = calibration->frame_size;
    request.calibration_id = calibration->id;
    try {
      return impl_->parts.store.create_session(request).id;
    } catch (const StoreError& error) {
      // Linking the set's images found one changed since the listing looked.
      if (error.code() == StoreErrorCode::Damaged) {
        throw SequencerRefusal("calibration_damaged", error.what());
      }
      throw;
    }
  });
}

std::string Sequencer::resume(const std::string& session_id) {
  return start_job(*impl_, JobKind::Resume, [&] {
    const SessionInfo before = impl_->parts.store.session(session_id);
    if (before.state == kUnreadable) {
      throw SequencerRefusal("session_unreadable",
                             "session " + session_id + " cannot be resumed: " + before.problem +
                                 "; repair its session.json from a backup, or delete the session");
    }
    if (before.state == kDamaged) {
      throw SequencerRefusal("session_damaged",
                             "session " + session_id + " cannot be resumed: " + before.problem +
                                 "; restore the files from a backup, or delete the session and "
                                 "capture it again");
    }
    if (before.state != kInterrupted && before.state != kFailed) {
      throw SequencerRefusal("not_resumable", "session " + session_id + " is " + before.state +
                                                  "; only an interrupted or failed session can "
                                                  "be resumed");
    }
    try {
      impl_->parts.store.resume_session(session_id);
    } catch (const StoreError& error) {
      if (error.code() == StoreErrorCode::Damaged) {
        throw SequencerRefusal("session_damaged", error.what());
      }
      throw;
    }
    return session_id;
  });
}

bool Sequencer::cancel() {
  return impl_->cancel();
}

bool Sequencer::answer_prompt(std::optional<std::uint64_t> prompt_id) {
  return impl_->parts.prompts.answer(prompt_id);
}

SequencerStatus Sequencer::status() const {
  return impl_->status();
}

bool Sequencer::wait_idle(std::chrono::milliseconds timeout) const {
  return impl_->wait_idle(timeout);
}

}  // namespace horizon::daemon
