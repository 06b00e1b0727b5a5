#include <map>
#include <string_view>
#include <variant>

#include "sections.hpp"

namespace horizon::config {
namespace {

std::string describe_bank(const RelayConfig& relays, int count) {
  const std::string range = "channels 0 to " + std::to_string(count - 1);
  if (relays.backend == "gpio")
    return "relays.gpio.lines lists " + std::to_string(count) + " lines, " + range;
  if (relays.backend == "usb-hid")
    return "the usb-hid board has " + std::to_string(count) + " relays, " + range;
  return "the sim relay bank has " + range;
}

// Frames the camera takes with the lamp on: the ones it throws away after a
// lamp change, then the ones it averages.
int frames_per_capture(const CameraConfig& camera) {
  int frames = camera.frames_to_average;
  if (const auto* v4l2 = std::get_if<V4l2Camera>(&camera.params))
    frames += v4l2->frames_to_discard;
  return frames;
}

// "gpiochip0" and "/dev/gpiochip0" name the same chip.
bool same_chip(std::string_view a, std::string_view b) {
  const auto bare = [](std::string_view name) {
    return name.starts_with("/dev/") ? name.substr(5) : name;
  };
  return bare(a) == bare(b);
}

}  // namespace

void check_distinct_channels(const std::vector<LampEntry>& lamps, Issues& issues) {
  std::map<int, const LampEntry*> owner_of;
  for (const auto& entry : lamps) {
    if (!entry.channel_valid)
      continue;
    const int channel = entry.lamp.relay_channel;
    const auto [found, inserted] = owner_of.emplace(channel, &entry);
    if (!inserted)
      issues.add(entry.path + ".relay_channel",
                 "channel " + std::to_string(channel) + " is already used by lamp " +
                     found->second->lamp.name + " (" + found->second->path + ")");
  }
}

void check_channels_in_bank(const std::vector<LampEntry>& lamps, const RelayConfig& relays,
                            Issues& issues) {
  const int count = relay_channel_count(relays);
  for (const auto& entry : lamps) {
    const int channel = entry.lamp.relay_channel;
    if (entry.channel_valid && channel >= count)
      issues.add(entry.path + ".relay_channel", "channel " + std::to_string(channel) +
                                                    " is outside the relay bank (" +
                                                    describe_bank(relays, count) + ")");
  }
}

void check_gpio_line_conflicts(const RelayConfig& relays, const OperatorInputConfig& input,
                               Issues& issues) {
  const auto* gpio_relays = std::get_if<GpioRelays>(&relays.params);
  if (relays.backend != "gpio" || gpio_relays == nullptr || !input.gpio ||
      !same_chip(input.gpio->chip, gpio_relays->chip))
    return;
  const auto check_line = [&](unsigned line, const std::string& key) {
    for (std::size_t i = 0; i < gpio_relays->lines.size(); ++i) {
      if (gpio_relays->lines[i] == line)
        issues.add("operator_input.gpio." + key,
                   "line " + std::to_string(line) + " of " + in_quotes(input.gpio->chip) +
                       " already drives relay channel " + std::to_string(i) +
                       " (relays.gpio.lines[" + std::to_string(i) + "])");
    }
  };
  check_line(input.gpio->continue_line, "continue_line");
  if (input.gpio->interlock_line)
    check_line(*input.gpio->interlock_line, "interlock_line");
}

// The lamp guard switches a lamp off after max_lamp_on_ms whatever happens, so
// a capture that needs longer would fail on the bench every time.
void check_lamp_on_time(const CameraConfig& camera, const Timing& timing, Issues& issues) {
  const int frames = frames_per_capture(camera);
  const double exposure_ms = camera.exposure_us / 1000.0;
  const double needed_ms = timing.lamp_settle_ms + frames * exposure_ms;
  if (needed_ms < timing.max_lamp_on_ms)
    return;
  issues.add("timing.max_lamp_on_ms",
             format_number(timing.max_lamp_on_ms) + " ms is too short: one capture keeps the " +
                 "lamp on for at least " + format_number(needed_ms) + " ms (settle " +
                 std::to_string(timing.lamp_settle_ms) + " ms + " + std::to_string(frames) +
                 " frames of " + format_number(exposure_ms) +
                 " ms), and the lamp guard would cut it off");
}

}  // namespace horizon::config
