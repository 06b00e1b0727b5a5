// hw-check's capture sequence: dark frame, then each lamp in turn.

#include "horizon/tools/hw_check.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <thread>

#include "horizon/drivers/frame_grabber.hpp"
#include "horizon/drivers/registry.hpp"

namespace horizon::tools {

namespace {

using Clock = std::chrono::steady_clock;

// Every lamp off on the way out, also when a capture throws; the exception
// already on its way is the one to report.
class LampsOffOnExit {
 public:
  explicit LampsOffOnExit(drivers::LampGuard& guard) : guard_(guard) {}
  LampsOffOnExit(const LampsOffOnExit&) = delete;
  LampsOffOnExit& operator=(const LampsOffOnExit&) = delete;
  ~LampsOffOnExit() {
    try {
      guard_.all_off();
    } catch (const std::exception& error) {
      spdlog::error("hw-check: switching the lamps off at the end: {}", error.what());
    }
  }

 private:
  drivers::LampGuard& guard_;
};

std::vector<std::string> device_lines(const HwCheckRig& rig) {
  return {"relays: " + rig.guard.describe_bank(), "camera: " + rig.camera.describe(),
          "operator input: " + (rig.input ? rig.input->describe() : std::string("none fitted"))};
}

// Waits out the settle time first, so the camera is not asked for frames the
// grabber would only drop; it still drops any that began too early.
drivers::Frame settled_frame(drivers::Camera& camera, const HwCheckOptions& options,
                             Clock::time_point switched) {
  drivers::GrabRequest request;
  request.not_before = switched + options.settle;
  request.extra_frames_to_discard = options.extra_frames_to_discard;
  request.frames_to_average = options.frames_to_average;
  request.frame_timeout = options.frame_timeout;
  std::this_thread::sleep_until(request.not_before);
  return drivers::grab_settled(camera, request).frame;
}

LampCheck check_lamp(const HwCheckRig& rig, const config::RigConfig& config,
                     const config::Lamp& lamp, const HwCheckOptions& options) {
  rig.guard.switch_on(lamp.relay_channel);
  const Clock::time_point switched = Clock::now();
  const drivers::Frame frame = settled_frame(rig.camera, options, switched);
  rig.guard.switch_off(lamp.relay_channel);
  LampCheck check;
  check.lamp = lamp.name;
  check.channel = lamp.relay_channel;
  check.frame = frame_stats(frame.image, config.camera, options.thresholds);
  return check;
}

}  // namespace

HwCheckOptions hw_check_options(const config::RigConfig& rig) {
  HwCheckOptions options;
  options.settle = std::chrono::milliseconds(rig.timing.lamp_settle_ms);
  const drivers::GrabRequest grab = drivers::grab_request_of(rig);
  options.frames_to_average = grab.frames_to_average;
  options.extra_frames_to_discard = grab.extra_frames_to_discard;
  options.frame_timeout = grab.frame_timeout;
  return options;
}

HwCheckReport run_hw_check(const HwCheckRig& rig, const config::RigConfig& config,
                           const HwCheckOptions& options, const HwCheckProgress& progress) {
  const auto say = [&](const std::string& text) {
    if (progress) {
      progress(text);
    }
  };
  HwCheckReport report;
  report.devices = device_lines(rig);
  const drivers::CameraSettings settings = rig.camera.settings();
  report.exposure_us = settings.exposure_us;
  report.gain = settings.gain;

  const LampsOffOnExit off_on_exit(rig.guard);
  say("dark frame (all lamps off)");
  rig.guard.all_off();
  const drivers::Frame dark = settled_frame(rig.camera, options, Clock::now());
  report.dark = frame_stats(dark.image, config.camera, options.thresholds);
  for (const config::Lamp& lamp : config.lamps) {
    say("lamp " + lamp.name + " (channel " + std::to_string(lamp.relay_channel) + ")");
    report.lamps.push_back(check_lamp(rig, config, lamp, options));
  }
  judge_lamps(report, config, options.thresholds);
  return report;
}

}  // namespace horizon::tools
