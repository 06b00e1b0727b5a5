#pragma once

// Locks exposure, gain and white balance so every frame of a session is taken
// with the same camera settings: photometry compares pixel values across lamps,
// which automatic exposure would rescale.

#include <optional>

#include "device.hpp"
#include "horizon/drivers/camera.hpp"

namespace horizon::drivers::v4l2 {

// V4L2_CID_EXPOSURE_ABSOLUTE counts in units of 100 us.
inline constexpr double kExposureUnitUs = 100.0;

struct AppliedControls {
  double exposure_us = 0.0;  // read back from the device
  std::optional<int> gain;   // raw V4L2_CID_GAIN read back; none when the device has no gain
  bool white_balance_locked = false;  // false: the device has no auto white balance to stop
};

// Sets, in this order, EXPOSURE_AUTO = MANUAL, EXPOSURE_ABSOLUTE, AUTOGAIN off
// and GAIN (when present), AUTO_WHITE_BALANCE off (when present), each checked
// with VIDIOC_QUERYCTRL first and read back with VIDIOC_G_CTRL. Throws
// Unsupported when exposure cannot be locked and ReadBackMismatch when an
// automatic mode does not switch off.
AppliedControls lock_manual_controls(Device& device, const CameraSettings& settings);

// The value of a control of range [minimum, maximum] and `step` nearest to `wanted`.
int clamp_to_control(double wanted, int minimum, int maximum, int step);

}  // namespace horizon::drivers::v4l2
