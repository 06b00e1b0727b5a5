#include "horizon/daemon/lamp_capture.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <mutex>

#include "horizon/drivers/frame_grabber.hpp"
#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/registry.hpp"

namespace horizon::daemon {

namespace {

using Clock = std::chrono::steady_clock;
using drivers::FaultCode;
using drivers::HardwareFault;

std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", 100.0 * fraction);
  return text;
}

void throw_if_cancelled(const std::stop_token& stop) {
  if (stop.stop_requested()) {
    throw CaptureFault("cancelled", "the capture was cancelled; every lamp is off");
  }
}

bool retryable(FaultCode code) {
  return code == FaultCode::FrameTimeout || code == FaultCode::FrameDropped;
}

// A relay or guard fault while switching, in the words of the step.
[[noreturn]] void throw_switch_fault(const std::string& what, const HardwareFault& fault) {
  const std::string code = fault.code() == FaultCode::Interlock        ? "interlock_open"
                           : fault.code() == FaultCode::OnTimeExceeded ? "lamp_on_too_long"
                           : fault.code() == FaultCode::LockedOut      ? "locked_out"
                                                                       : "relay_fault";
  throw CaptureFault(code, "could not switch " + what + ": " + fault.what());
}

// Every lamp off whatever happens inside the step; a failure here is logged by
// the guard and must not hide the fault already on its way.
class LampsOff {
 public:
  explicit LampsOff(drivers::LampGuard& guard) : guard_(guard) {}
  LampsOff(const LampsOff&) = delete;
  LampsOff& operator=(const LampsOff&) = delete;
  ~LampsOff() {
    try {
      guard_.all_off();
    } catch (...) {  // NOLINT(bugprone-empty-catch): the guard has logged it
    }
  }

 private:
  drivers::LampGuard& guard_;
};

}  // namespace

LampCaptureSettings lamp_capture_settings(const config::RigConfig& rig) {
  LampCaptureSettings settings;
  settings.settle = std::chrono::milliseconds(rig.timing.lamp_settle_ms);
  const drivers::GrabRequest grab = drivers::grab_request_of(rig);
  settings.frames_to_average = grab.frames_to_average;
  settings.extra_frames_to_discard = grab.extra_frames_to_discard;
  settings.frame_timeout = grab.frame_timeout;
  return settings;
}

LampCapture::LampCapture(drivers::LampGuard& guard, drivers::Camera& camera, LampLedger* ledger,
                         LampCaptureSettings settings)
    : guard_(guard), camera_(camera), ledger_(ledger), settings_(settings) {}

void LampCapture::wait_until(Clock::time_point when, std::stop_token stop) const {
  std::mutex mutex;
  std::condition_variable_any never;
  std::unique_lock lock(mutex);
  never.wait_until(lock, stop, when, [] { return false; });
  throw_if_cancelled(stop);
}

CapturedImage LampCapture::grab(const std::string& what, Clock::time_point settled,
                                std::stop_token stop) {
  wait_until(settled, stop);
  drivers::GrabRequest request;
  request.not_before = settled;
  request.extra_frames_to_discard = settings_.extra_frames_to_discard;
  request.frames_to_average = settings_.frames_to_average;
  request.frame_timeout = settings_.frame_timeout;
  for (int attempt = 1;; ++attempt) {
    try {
      const drivers::GrabbedImage grabbed = drivers::grab_settled(camera_, request);
      throw_if_cancelled(stop);
      CapturedImage out;
      out.image = grabbed.frame.image;
      out.metadata = grabbed.frame.metadata;
      out.captured_at = std::chrono::system_clock::now();
      out.mean = cv::mean(out.image)[0] / 65535.0;
      out.saturated_fraction = static_cast<double>(cv::countNonZero(out.image == 65535)) /
                               static_cast<double>(std::max<std::size_t>(out.image.total(), 1));
      out.frames_dropped = grabbed.frames_dropped;
      out.attempts = attempt;
      return out;
    } catch (const HardwareFault& fault) {
      throw_if_cancelled(stop);
      if (!retryable(fault.code())) {
        throw CaptureFault("camera_fault",
                           "the camera failed while taking " + what + ": " + fault.what());
      }
      if (attempt > settings_.frame_retries) {
        throw CaptureFault("camera_timeout", "the camera sent no usable frame for " + what +
                                                 " after " + std::to_string(attempt) +
                                                 " tries: " + fault.what());
      }
    }
  }
}

void LampCapture::check_saturation(const std::string& what, const CapturedImage& image) const {
  if (image.saturated_fraction > settings_.max_saturated_fraction) {
    throw CaptureFault("saturated", what + " is saturated: " + percent(image.saturated_fraction) +
                                        " of the pixels are at full scale (at most " +
                                        percent(settings_.max_saturated_fraction) +
                                        "); shorten the exposure or lower the gain");
  }
}

CapturedImage LampCapture::dark(std::stop_token stop) {
  const LampsOff off(guard_);
  throw_if_cancelled(stop);
  try {
    guard_.all_off();
  } catch (const HardwareFault& fault) {
    throw_switch_fault("every lamp off for the dark frame", fault);
  }
  const CapturedImage image = grab("the dark frame", Clock::now() + settings_.settle, stop);
  check_saturation("the dark frame", image);
  return image;
}

CapturedImage LampCapture::under_lamp(const config::Lamp& lamp, const CapturedImage& dark,
                                      std::stop_token stop) {
  const std::string what = "the image under lamp " + lamp.name;
  const LampsOff off(guard_);
  throw_if_cancelled(stop);
  Clock::time_point on;
  try {
    guard_.switch_on(lamp.relay_channel);
    on = Clock::now();
  } catch (const HardwareFault& fault) {
    throw_switch_fault("lamp " + lamp.name + " on", fault);
  }
  const auto record_on_time = [&] {
    if (ledger_ != nullptr) {
      ledger_->record(lamp.name, on, Clock::now());
    }
  };
  // On the way out with a fault, a ledger that cannot be written (a full
  // disk) must not hide the fault: the fault is the cause the operator needs.
  const auto record_on_time_quietly = [&]() noexcept {
    try {
      record_on_time();
    } catch (const std::exception& error) {
      spdlog::warn("lamp capture: {}", error.what());
    }
  };
  CapturedImage image;
  try {
    image = grab(what, on + settings_.settle, stop);
  } catch (...) {
    record_on_time_quietly();
    throw;
  }
  try {
    guard_.switch_off(lamp.relay_channel);
  } catch (const HardwareFault& fault) {
    record_on_time_quietly();
    throw_switch_fault("lamp " + lamp.name + " off", fault);
  }
  record_on_time();
  check_saturation(what, image);
  const double light = image.mean - dark.mean;
  if (light < settings_.min_light_over_dark) {
    throw CaptureFault("lamp_not_lighting",
                       "lamp " + lamp.name + " (relay channel " +
                           std::to_string(lamp.relay_channel) + ") did not light: its image is " +
                           percent(std::max(light, 0.0)) +
                           " of full scale brighter than the dark frame; check the bulb, its fuse "
                           "and its relay wiring");
  }
  return image;
}

}  // namespace horizon::daemon
