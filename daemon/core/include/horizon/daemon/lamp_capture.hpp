#pragma once

// One image of the bench under one lamp, or with every lamp off: the step the
// calibration and the capture repeat. The lamp goes on through the lamp guard,
// the settle time passes, frames exposed before it are dropped and K averaged,
// the lamp goes off, and the image is checked (frame timeouts retried, a lamp
// that did not light, saturation). Every failure leaves all lamps off and
// names the lamp and the cause in a technician's words.

#include <chrono>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <stop_token>
#include <string>

#include "horizon/config/rig_config.hpp"
#include "horizon/daemon/lamp_ledger.hpp"
#include "horizon/drivers/camera.hpp"
#include "horizon/drivers/lamp_guard.hpp"

namespace horizon::daemon {

struct LampCaptureSettings {
  std::chrono::milliseconds settle{200};
  int frames_to_average = 1;
  int extra_frames_to_discard = 0;
  std::chrono::milliseconds frame_timeout{2000};
  int frame_retries = 2;  // a timed-out or dropped frame is tried again this often
  // More than this fraction of pixels at the top code is a saturated image.
  double max_saturated_fraction = 0.01;
  // A lamp whose image is brighter than the dark frame by less than this
  // fraction of full scale (in camera units) did not light.
  double min_light_over_dark = 0.002;
};

// The rig's settle time, frames to average, frames to discard (V4L2) and a
// frame timeout that allows for the exposure.
LampCaptureSettings lamp_capture_settings(const config::RigConfig& rig);

// A failed step. `code` is stable for the API: "camera_timeout",
// "lamp_not_lighting", "saturated", "relay_fault", "camera_fault",
// "interlock_open", "lamp_on_too_long", "cancelled".
class CaptureFault : public std::runtime_error {
 public:
  CaptureFault(std::string code, const std::string& message)
      : std::runtime_error(message), code_(std::move(code)) {}
  const std::string& code() const { return code_; }

 private:
  std::string code_;
};

struct CapturedImage {
  cv::Mat image;  // CV_16UC1, camera units
  drivers::FrameMetadata metadata;
  std::chrono::system_clock::time_point captured_at;
  double mean = 0.0;                // fraction of full scale
  double saturated_fraction = 0.0;  // of the pixels
  int frames_dropped = 0;
  int attempts = 1;
};

class LampCapture {
 public:
  // `ledger` may be null (no bookkeeping, e.g. in hw-check).
  LampCapture(drivers::LampGuard& guard, drivers::Camera& camera, LampLedger* ledger,
              LampCaptureSettings settings);

  // Every lamp off, after the settle time.
  CapturedImage dark(std::stop_token stop);
  // Under one lamp, checked against `dark` (the same target's dark frame).
  CapturedImage under_lamp(const config::Lamp& lamp, const CapturedImage& dark,
                           std::stop_token stop);

 private:
  CapturedImage grab(const std::string& what, std::chrono::steady_clock::time_point settled,
                     std::stop_token stop);
  void wait_until(std::chrono::steady_clock::time_point when, std::stop_token stop) const;
  void check_saturation(const std::string& what, const CapturedImage& image) const;

  drivers::LampGuard& guard_;
  drivers::Camera& camera_;
  LampLedger* ledger_;
  LampCaptureSettings settings_;
};

}  // namespace horizon::daemon
