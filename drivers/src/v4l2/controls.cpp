#include "controls.hpp"

#include <linux/videodev2.h>

#include <algorithm>
#include <cerrno>
#include <cmath>

namespace horizon::drivers::v4l2 {

namespace {

// A control the device has and that is not disabled, or nullopt.
std::optional<v4l2_queryctrl> query_control(Device& device, __u32 id, const std::string& name) {
  v4l2_queryctrl query{};
  query.id = id;
  if (device.ioctl(VIDIOC_QUERYCTRL, &query) < 0) {
    if (errno == EINVAL) {
      return std::nullopt;
    }
    throw fault_from_errno(errno, device.path(), "VIDIOC_QUERYCTRL " + name);
  }
  if ((query.flags & V4L2_CTRL_FLAG_DISABLED) != 0) {
    return std::nullopt;
  }
  return query;
}

bool menu_has(Device& device, __u32 id, __u32 index) {
  v4l2_querymenu item{};
  item.id = id;
  item.index = index;
  return device.ioctl(VIDIOC_QUERYMENU, &item) == 0;
}

int set_and_read_back(Device& device, __u32 id, int value, const std::string& name) {
  v4l2_control control{};
  control.id = id;
  control.value = value;
  device.ioctl_or_throw(VIDIOC_S_CTRL, &control, "VIDIOC_S_CTRL " + name);
  control = v4l2_control{};
  control.id = id;
  device.ioctl_or_throw(VIDIOC_G_CTRL, &control, "VIDIOC_G_CTRL " + name);
  return control.value;
}

void set_exactly(Device& device, __u32 id, int value, const std::string& name) {
  const int read_back = set_and_read_back(device, id, value, name);
  if (read_back != value) {
    throw HardwareFault(FaultCode::ReadBackMismatch,
                        "the camera " + device.path() + " did not take " + name + " = " +
                            std::to_string(value) + " (it reads back " + std::to_string(read_back) +
                            "); its automatic mode stays on");
  }
}

HardwareFault cannot_lock_exposure(const Device& device, const std::string& why) {
  return HardwareFault(FaultCode::Unsupported,
                       "the camera " + device.path() + " " + why +
                           ", so its exposure cannot be locked; automatic exposure would "
                           "break photometry, so use a camera with manual exposure");
}

void switch_to_manual_exposure(Device& device) {
  const auto mode = query_control(device, V4L2_CID_EXPOSURE_AUTO, "EXPOSURE_AUTO");
  if (!mode || mode->type != V4L2_CTRL_TYPE_MENU) {
    throw cannot_lock_exposure(device, "has no exposure mode control (V4L2_CID_EXPOSURE_AUTO)");
  }
  if (!menu_has(device, V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL)) {
    throw cannot_lock_exposure(device, "offers only automatic exposure modes");
  }
  set_exactly(device, V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL, "EXPOSURE_AUTO");
}

double set_exposure(Device& device, double exposure_us) {
  const auto absolute = query_control(device, V4L2_CID_EXPOSURE_ABSOLUTE, "EXPOSURE_ABSOLUTE");
  if (!absolute) {
    throw cannot_lock_exposure(device, "has no exposure time control (EXPOSURE_ABSOLUTE)");
  }
  const int units = clamp_to_control(exposure_us / kExposureUnitUs, absolute->minimum,
                                     absolute->maximum, absolute->step);
  return set_and_read_back(device, V4L2_CID_EXPOSURE_ABSOLUTE, units, "EXPOSURE_ABSOLUTE") *
         kExposureUnitUs;
}

// V4L2 gain has no unit: the configured gain is taken as the device's raw value.
std::optional<int> set_gain(Device& device, double gain) {
  if (query_control(device, V4L2_CID_AUTOGAIN, "AUTOGAIN")) {
    set_exactly(device, V4L2_CID_AUTOGAIN, 0, "AUTOGAIN");
  }
  const auto control = query_control(device, V4L2_CID_GAIN, "GAIN");
  if (!control) {
    return std::nullopt;
  }
  const int raw = clamp_to_control(gain, control->minimum, control->maximum, control->step);
  return set_and_read_back(device, V4L2_CID_GAIN, raw, "GAIN");
}

bool lock_white_balance(Device& device) {
  if (!query_control(device, V4L2_CID_AUTO_WHITE_BALANCE, "AUTO_WHITE_BALANCE")) {
    return false;
  }
  set_exactly(device, V4L2_CID_AUTO_WHITE_BALANCE, 0, "AUTO_WHITE_BALANCE");
  return true;
}

}  // namespace

int clamp_to_control(double wanted, int minimum, int maximum, int step) {
  const double bounded =
      std::clamp(wanted, static_cast<double>(minimum), static_cast<double>(maximum));
  const int safe_step = std::max(step, 1);
  const long steps = std::lround((bounded - minimum) / safe_step);
  const long value = minimum + steps * safe_step;
  // The maximum need not lie on the step grid: stay inside the range.
  return static_cast<int>(value > maximum ? value - safe_step : value);
}

AppliedControls lock_manual_controls(Device& device, const CameraSettings& settings) {
  AppliedControls applied;
  switch_to_manual_exposure(device);
  applied.exposure_us = set_exposure(device, settings.exposure_us);
  applied.gain = set_gain(device, settings.gain);
  applied.white_balance_locked = lock_white_balance(device);
  return applied;
}

}  // namespace horizon::drivers::v4l2
