#include "horizon/drivers/registry.hpp"

#include <algorithm>
#include <functional>

#include "horizon/drivers/gpio_backends.hpp"
#include "horizon/drivers/libcamera_camera.hpp"
#include "horizon/drivers/usb_hid_relay_bank.hpp"
#include "horizon/drivers/v4l2_camera.hpp"
#include "horizon/sim/sim_operator_input.hpp"

namespace horizon::drivers {

namespace {

// Runs `open`, turning a device fault into a StartupError at `json_path`.
template <typename Open>
auto opening(const std::string& source, const std::string& json_path, Open&& open) {
  try {
    return std::invoke(std::forward<Open>(open));
  } catch (const HardwareFault& fault) {
    throw StartupError(source, json_path, fault);
  }
}

std::string relay_device_path(const config::RelayConfig& relays) {
  if (relays.backend == "gpio") {
    return "relays.gpio.chip";
  }
  if (relays.backend == "usb-hid") {
    return "relays.usb-hid.serial";
  }
  return "relays.backend";
}

std::unique_ptr<RelayBank> make_relay_bank(const config::RelayConfig& relays) {
  if (const auto* gpio = std::get_if<config::GpioRelays>(&relays.params)) {
    return open_gpio_relay_bank(*gpio);
  }
  if (const auto* usb = std::get_if<config::UsbHidRelays>(&relays.params)) {
    return open_usb_hid_relay_bank(*usb);
  }
  throw HardwareFault(FaultCode::Unsupported,
                      "no relay backend named '" + relays.backend + "' (sim, gpio, usb-hid)");
}

std::string camera_device_path(const config::CameraConfig& camera) {
  if (camera.backend == "v4l2") {
    return "camera.v4l2.device";
  }
  if (camera.backend == "libcamera") {
    return "camera.libcamera.camera_id";
  }
  return "camera.backend";
}

std::unique_ptr<Camera> make_camera(const config::CameraConfig& camera) {
  if (std::holds_alternative<config::V4l2Camera>(camera.params)) {
    return make_v4l2_camera(camera);
  }
  if (std::holds_alternative<config::LibcameraCamera>(camera.params)) {
    return make_libcamera_camera(camera);
  }
  throw HardwareFault(FaultCode::Unsupported,
                      "no camera backend named '" + camera.backend + "' (sim, v4l2, libcamera)");
}

std::unique_ptr<OperatorInput> make_operator_input(const config::OperatorInputConfig& input) {
  if (input.backend == "none") {
    return nullptr;
  }
  if (input.backend == "sim") {
    return std::make_unique<sim::SimOperatorInput>();
  }
  if (input.backend == "gpio" && input.gpio) {
    return open_gpio_operator_input(*input.gpio);
  }
  throw HardwareFault(FaultCode::Unsupported,
                      "no operator input backend named '" + input.backend + "' (none, sim, gpio)");
}

void open_and_configure(Camera& camera, const config::CameraConfig& config) {
  camera.open();
  camera.configure(camera_settings_of(config));
}

}  // namespace

StartupError::StartupError(std::string source, std::string json_path, const HardwareFault& cause)
    : std::runtime_error(source + ": " + json_path + ": " + cause.what()),
      json_path_(std::move(json_path)),
      code_(cause.code()) {}

CameraSettings camera_settings_of(const config::CameraConfig& camera) {
  CameraSettings settings;
  settings.exposure_us = camera.exposure_us;
  settings.gain = camera.gain;
  if (const auto* v4l2 = std::get_if<config::V4l2Camera>(&camera.params)) {
    settings.width = v4l2->width;
    settings.height = v4l2->height;
    settings.pixel_format = v4l2->pixel_format;
  } else if (const auto* lc = std::get_if<config::LibcameraCamera>(&camera.params)) {
    settings.width = lc->width;
    settings.height = lc->height;
  }
  // The sim camera's size is its bench's (the sim block, or a command line's override).
  return settings;
}

GrabRequest grab_request_of(const config::RigConfig& rig) {
  GrabRequest request;
  request.frames_to_average = std::max(1, rig.camera.frames_to_average);
  if (const auto* v4l2 = std::get_if<config::V4l2Camera>(&rig.camera.params)) {
    request.extra_frames_to_discard = v4l2->frames_to_discard;
  }
  const auto exposure_ms = static_cast<long long>(rig.camera.exposure_us / 1000.0);
  request.frame_timeout = std::chrono::milliseconds(std::max(2000LL, 4 * exposure_ms + 1000));
  return request;
}

std::unique_ptr<RelayBank> open_relay_bank(const config::RigConfig& rig,
                                           const std::string& source) {
  if (rig.relays.backend == "sim") {
    // The same bank the sim backends build, without a bench to light: what a
    // forced all-off needs.
    return std::make_unique<sim::SimRelayBank>(sim_relay_params(rig));
  }
  return opening(source, relay_device_path(rig.relays),
                 [&] { return make_relay_bank(rig.relays); });
}

RigBackends open_rig_backends(const config::RigConfig& rig, const std::string& source,
                              const SimRigOverrides& sim_overrides) {
  RigBackends out;
  if (rig.camera.backend == "sim") {
    SimBackends sim = make_sim_backends(rig, sim_overrides);
    out.sim_bench = sim.bench;
    out.camera = std::move(sim.camera);
    if (rig.relays.backend == "sim") {
      out.relays = std::move(sim.relays);
    }
  } else {
    out.camera =
        opening(source, camera_device_path(rig.camera), [&] { return make_camera(rig.camera); });
  }
  // The camera first, then the relays: a bench without its camera cannot work,
  // so its relays are not claimed (and its lamps not touched) for nothing.
  opening(source, camera_device_path(rig.camera),
          [&] { open_and_configure(*out.camera, rig.camera); });
  if (!out.relays) {
    out.relays = open_relay_bank(rig, source);
  }
  out.operator_input = opening(source, "operator_input.gpio.chip",
                               [&] { return make_operator_input(rig.operator_input); });
  return out;
}

}  // namespace horizon::drivers
