// The steps every job repeats, with their progress reports and heartbeats.

#include "sequencer_job.hpp"

#include <algorithm>
#include <cmath>

#include "horizon/daemon/store/ids.hpp"

namespace horizon::daemon {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

std::string minutes_text(milliseconds duration) {
  const double minutes = static_cast<double>(duration.count()) / 60000.0;
  if (minutes >= 1.0) {
    return std::to_string(static_cast<long long>(std::lround(minutes))) + " min";
  }
  return std::to_string(duration.count() / 1000) + " s";
}

}  // namespace

JobContext::JobContext(SequencerCore& impl, const QueuedJob& job)
    : impl_(impl),
      kind_(job.kind),
      id_(job.id),
      stop_(job.stop),
      capture_(impl.parts.guard, impl.parts.camera, &impl.parts.ledger, impl.settings.capture) {}

void JobContext::throw_if_cancelled() const {
  if (stop_.stop_requested()) {
    throw JobFailure("cancelled", "cancelled by the operator; every lamp is off");
  }
}

void JobContext::report(const std::string& state, const std::string& step) {
  JobProgress progress;
  progress.state = state;
  progress.step = step;
  progress.lamp = lamp_;
  impl_.report(progress);
}

void JobContext::prompt(const std::string& kind, const std::string& message) {
  throw_if_cancelled();
  lamp_.clear();
  report("waiting_for_operator", "waiting for the operator: " + message);
  const PromptTick tick{std::max(milliseconds(1), settings().heartbeat_interval / 2),
                        [this] { impl_.beat(); }};
  const PromptOutcome outcome =
      impl_.parts.prompts.ask(kind, message, settings().prompt_timeout, stop_, tick);
  if (outcome == PromptOutcome::Cancelled) {
    throw_if_cancelled();
  }
  if (outcome != PromptOutcome::Continue) {
    throw JobFailure("prompt_timed_out", "nobody answered \"" + message + "\" within " +
                                             minutes_text(settings().prompt_timeout) +
                                             "; every lamp is off: start again when the bench "
                                             "is ready");
  }
  if (impl_.placer) {
    impl_.placer(kind);
  }
  throw_if_cancelled();
}

void JobContext::plan_images(int total, double share_of_job) {
  images_taken_ = 0;
  images_total_ = total;
  impl_.plan_images(total, share_of_job);
}

CapturedImage JobContext::dark(const std::string& step) {
  lamp_.clear();
  writer_.rethrow_if_failed();
  report("capturing", step);
  return capture_.dark(stop_);
}

CapturedImage JobContext::under_lamp(const std::string& lamp, const CapturedImage& dark,
                                     const std::string& step) {
  lamp_ = lamp;
  // No lamp goes on once an image could not be stored (a full disk): the job
  // ends with that write's failure instead.
  writer_.rethrow_if_failed();
  wait_for_cooling(lamp);
  report("capturing", step);
  return capture_.under_lamp(rig().lamp(lamp), dark, stop_);
}

void JobContext::store_image(const ImageSlot& slot, const CapturedImage& image) {
  SessionStore& store = impl_.parts.store;
  SequencerCore& core = impl_;
  const bool calibration = kind_ == JobKind::Calibration;
  writer_.submit([&store, &core, calibration, id = id_, slot, pixels = image.image,
                  details = image_details(image)] {
    if (calibration) {
      store.write_calibration_image(id, slot, pixels, details);
    } else {
      store.write_session_image(id, slot, pixels, details);
    }
    // Only now: the image, its manifest entry and their folders are fsynced.
    core.image_stored();
  });
  ++images_taken_;
  report("capturing", images_taken_ < images_total_ ? "image taken" : "every image taken");
  lamp_.clear();
}

void JobContext::pipeline_progress(const std::string& stage, double fraction) {
  lamp_.clear();
  JobProgress progress;
  progress.state = "processing";
  progress.step = "pipeline: " + stage;
  progress.pipeline_fraction = std::clamp(fraction, 0.0, 1.0);
  impl_.report(progress);
}

void JobContext::wait_for_cooling(const std::string& lamp) {
  const LampCaptureSettings& capture = settings().capture;
  const auto exposure =
      std::chrono::microseconds(static_cast<long long>(std::ceil(rig().camera.exposure_us)));
  const int frames = capture.frames_to_average + capture.extra_frames_to_discard;
  const milliseconds planned =
      capture.settle + std::chrono::ceil<milliseconds>(exposure * std::max(frames, 1));
  const Clock::time_point now = Clock::now();
  const milliseconds wait = impl_.parts.ledger.cooling_wait(lamp, planned, now);
  if (wait <= milliseconds(0)) {
    return;
  }
  report("capturing",
         "lamp " + lamp + " is cooling for " + minutes_text(wait) + " (its duty-cycle budget)");
  wait_sliced(now + wait);
}

void JobContext::wait_sliced(Clock::time_point until) {
  std::mutex mutex;
  std::condition_variable_any never;
  const milliseconds slice = std::max(milliseconds(1), settings().heartbeat_interval / 2);
  std::unique_lock lock(mutex);
  while (Clock::now() < until && !stop_.stop_requested()) {
    never.wait_until(lock, stop_, std::min(until, Clock::now() + slice), [] { return false; });
    impl_.beat();
  }
  throw_if_cancelled();
}

std::vector<std::string> standard_lamps(const config::RigConfig& rig) {
  std::vector<std::string> names;
  for (const char* name : config::kLampNames) {
    const bool fitted = std::any_of(rig.lamps.begin(), rig.lamps.end(),
                                    [&](const config::Lamp& lamp) { return lamp.name == name; });
    if (fitted) {
      names.emplace_back(name);
    }
  }
  return names;
}

nlohmann::json image_details(const CapturedImage& image) {
  return {{"captured_at", iso_utc(image.captured_at)},
          {"mean", image.mean},
          {"saturated_fraction", image.saturated_fraction},
          {"attempts", image.attempts},
          {"frames_dropped", image.frames_dropped}};
}

}  // namespace horizon::daemon
