#pragma once

// `horizon hw-check`: the first thing a technician runs on a new bench. It
// captures a dark frame with every lamp off, then one frame under each lamp in
// turn (through the lamp guard), and judges each lamp against the dark frame
// and the other lamps, so the verdicts hold on any rig and any target.

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "horizon/config/rig_config.hpp"
#include "horizon/drivers/camera.hpp"
#include "horizon/drivers/lamp_guard.hpp"
#include "horizon/drivers/operator_input.hpp"

namespace horizon::tools {

// Every figure is linear (camera response undone, black level subtracted), as
// a fraction of full scale. docs/hardware.md explains each threshold.
struct HwCheckThresholds {
  // A lamp whose light over dark is below this fraction of the brightest
  // lamp's is dead (or unplugged, or aimed away): lamps of one rig differ by
  // tens of percent, not by ten times.
  double dead_fraction_of_brightest = 0.1;
  // Below this much light over dark (0.2 % of full scale) a lamp lit nothing
  // measurable, whatever the other lamps did.
  double min_light_over_dark = 0.002;
  // More than this fraction of pixels clipped (1 %) is saturated: the pipeline
  // must ignore clipped pixels, and a lamp that clips 1 % clips highlights.
  double max_saturated_fraction = 0.01;
  // The bright end of the image (its 99th percentile) below this (25 %) wastes
  // most of the sensor's range: too dark.
  double min_bright_end = 0.25;
  // The suggested exposure puts the bright end here (70 %), leaving headroom
  // for brighter targets and lamp drift.
  double target_bright_end = 0.7;
  double bright_end_percentile = 0.99;
};

struct HwCheckOptions {
  std::chrono::milliseconds settle{200};  // after each switch, before the frame
  int frames_to_average = 1;
  int extra_frames_to_discard = 0;
  std::chrono::milliseconds frame_timeout{2000};
  HwCheckThresholds thresholds;
};

// The rig's settle time, frames to average and (V4L2) frames to discard.
HwCheckOptions hw_check_options(const config::RigConfig& rig);

// What one frame shows, linear.
struct FrameStats {
  double mean = 0.0;
  double bright_end = 0.0;          // the bright_end_percentile of the pixels
  double saturated_fraction = 0.0;  // pixels at or above the clipping code
};

enum class LampVerdict { Ok, DeadLamp, Saturated, TooDark };

struct LampCheck {
  std::string lamp;
  int channel = 0;
  FrameStats frame;
  double over_dark = 0.0;  // frame.mean minus the dark frame's mean
  LampVerdict verdict = LampVerdict::Ok;
  std::optional<double> suggested_exposure_us;  // with TooDark
};

struct HwCheckReport {
  std::vector<std::string> devices;  // "relays: ...", "camera: ...", "operator input: ..."
  double exposure_us = 0.0;
  double gain = 1.0;
  FrameStats dark;
  std::vector<LampCheck> lamps;    // in the rig's lamp order
  std::vector<std::string> notes;  // advice below the table
};

struct HwCheckRig {
  drivers::LampGuard& guard;
  drivers::Camera& camera;                  // opened and configured
  drivers::OperatorInput* input = nullptr;  // null: none fitted
};

using HwCheckProgress = std::function<void(const std::string&)>;

// Captures and judges. Every lamp is off when it returns or throws; a device
// fault propagates as drivers::HardwareFault.
HwCheckReport run_hw_check(const HwCheckRig& rig, const config::RigConfig& config,
                           const HwCheckOptions& options, const HwCheckProgress& progress = {});

// The statistics of a CV_16UC1 frame, linearised with the rig camera's response.
FrameStats frame_stats(const cv::Mat& frame, const config::CameraConfig& camera,
                       const HwCheckThresholds& thresholds);

// Sets every lamp's over_dark, verdict and suggested exposure, and the notes.
void judge_lamps(HwCheckReport& report, const config::RigConfig& config,
                 const HwCheckThresholds& thresholds);

// "ok", "dead lamp", "saturated", "too dark (try exposure 45000 µs)".
std::string verdict_text(const LampCheck& lamp);

// The table: a header, then one row per lamp that starts with its name and
// ends with its verdict.
std::string format_hw_check(const HwCheckReport& report);

}  // namespace horizon::tools
