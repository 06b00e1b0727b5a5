#include "horizon/config/summary.hpp"

#include <variant>

#include "wording.hpp"

namespace horizon::config {
namespace {

std::string describe_relays(const RelayConfig& relays) {
  if (const auto* gpio = std::get_if<GpioRelays>(&relays.params); gpio && relays.backend == "gpio")
    return "gpio relays on " + gpio->chip + " (" + std::to_string(gpio->lines.size()) + " lines)";
  if (const auto* usb = std::get_if<UsbHidRelays>(&relays.params))
    return "usb-hid relay board with " + std::to_string(usb->channels) + " relays" +
           (usb->serial.empty() ? std::string() : " (serial " + usb->serial + ")");
  return "sim relays";
}

std::string size_of(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

std::string describe_camera_backend(const CameraConfig& camera) {
  if (const auto* v4l2 = std::get_if<V4l2Camera>(&camera.params))
    return "v4l2 camera " + v4l2->device + " at " + size_of(v4l2->width, v4l2->height) + " " +
           v4l2->pixel_format;
  if (const auto* libcamera = std::get_if<LibcameraCamera>(&camera.params))
    return "libcamera camera " +
           (libcamera->camera_id.empty() ? std::string("(the only one)") : libcamera->camera_id) +
           " at " + size_of(libcamera->width, libcamera->height);
  const auto& sim = std::get<SimCamera>(camera.params);
  return "sim camera (scene " + sim.scene + ") at " + size_of(sim.width, sim.height) + ", " +
         std::to_string(sim.bit_depth) + "-bit";
}

std::string describe_camera(const CameraConfig& camera) {
  return describe_camera_backend(camera) + ", exposure " + format_number(camera.exposure_us) +
         " us, gain " + format_number(camera.gain) + ", frames to average " +
         std::to_string(camera.frames_to_average);
}

std::string describe_lamps(const std::vector<Lamp>& lamps) {
  std::string text;
  for (const auto& lamp : lamps) {
    text += text.empty() ? "" : ", ";
    text += lamp.name + " " + std::to_string(lamp.relay_channel);
  }
  return text;
}

std::string describe_input(const OperatorInputConfig& input) {
  if (input.backend == "gpio" && input.gpio)
    return "gpio button on line " + std::to_string(input.gpio->continue_line) +
           (input.gpio->interlock_line
                ? " with interlock on line " + std::to_string(*input.gpio->interlock_line)
                : std::string(" without interlock"));
  return input.backend;
}

}  // namespace

std::string summarize(const RigConfig& rig) {
  return "Rig " + in_quotes(rig.name) + ": " + describe_relays(rig.relays) + "; " +
         describe_camera(rig.camera) + ". Lamps on relay channels: " + describe_lamps(rig.lamps) +
         ". Operator input: " + describe_input(rig.operator_input) + ". API on " +
         rig.api.listen_address + ":" + std::to_string(rig.api.port) + ", state in " +
         rig.state_dir.string() + ".";
}

}  // namespace horizon::config
