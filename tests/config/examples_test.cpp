// The example configs in config/ load, and read into the values they state.

#include <gtest/gtest.h>

#include <variant>

#include "config_test_support.hpp"
#include "horizon/config/summary.hpp"

namespace horizon::config::testing {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

RigConfig load_example(const std::string& file_name) {
  return load_rig_config(example_path(file_name));
}

std::vector<std::string> names_of(const std::vector<Lamp>& lamps) {
  std::vector<std::string> names;
  for (const auto& lamp : lamps)
    names.push_back(lamp.name);
  return names;
}

TEST(Examples, SimulatedBench) {
  const RigConfig rig = load_example("rig.sim.json");
  EXPECT_EQ(rig.name, "simulated bench");
  EXPECT_THAT(names_of(rig.lamps), ElementsAre("N", "NE", "E", "SE", "S", "SW", "W", "NW"));
  EXPECT_EQ(rig.lamp("NE").position_mm, (std::array<double, 3>{350.0, 350.0, 495.0}));
  EXPECT_EQ(rig.lamp("NW").relay_channel, 7);
  EXPECT_EQ(rig.relays.backend, "sim");
  EXPECT_EQ(std::get<SimRelays>(rig.relays.params).state_file, "/tmp/horizond-sim/relays.state");
  const auto& sim = std::get<SimCamera>(rig.camera.params);
  EXPECT_EQ(sim.width, 1600);
  EXPECT_EQ(sim.bit_depth, 12);
  EXPECT_EQ(sim.noise, NoiseLevel::Realistic);
  EXPECT_DOUBLE_EQ(sim.stray_light, 0.02);
  EXPECT_EQ(rig.operator_input.backend, "sim");
  EXPECT_EQ(rig.state_dir, "/tmp/horizond-sim");
}

TEST(Examples, GpioRelaysAndUvcCamera) {
  const RigConfig rig = load_example("rig.gpio-v4l2.json");
  const auto& gpio = std::get<GpioRelays>(rig.relays.params);
  EXPECT_EQ(gpio.chip, "gpiochip0");
  EXPECT_THAT(gpio.lines, ElementsAre(5u, 6u, 13u, 16u, 19u, 20u, 21u, 26u));
  EXPECT_EQ(gpio.active_low, std::vector<bool>(8, true));  // one bool applies to every line
  const auto& v4l2 = std::get<V4l2Camera>(rig.camera.params);
  EXPECT_EQ(v4l2.device, "/dev/video0");
  EXPECT_EQ(v4l2.width, 1920);
  EXPECT_EQ(v4l2.pixel_format, "YUYV");
  EXPECT_EQ(rig.camera.response.kind, ResponseKind::Srgb);
  ASSERT_TRUE(rig.operator_input.gpio.has_value());
  EXPECT_EQ(rig.operator_input.gpio->continue_line, 17u);
  EXPECT_EQ(rig.operator_input.gpio->interlock_line, 27u);
  EXPECT_EQ(rig.api.token_file, "/etc/horizond/token");
  EXPECT_THAT(rig.api.host_names, ElementsAre("bench-1.lab"));
}

TEST(Examples, UsbRelaysAndRaspberryPiCamera) {
  const RigConfig rig = load_example("rig.usbrelay-libcamera.json");
  const auto& usb = std::get<UsbHidRelays>(rig.relays.params);
  EXPECT_EQ(usb.serial, "");
  EXPECT_EQ(usb.channels, 8);
  EXPECT_EQ(relay_channel_count(rig.relays), 8);
  const auto& libcamera = std::get<LibcameraCamera>(rig.camera.params);
  EXPECT_EQ(libcamera.width, 2028);
  EXPECT_EQ(rig.camera.response.kind, ResponseKind::Gamma);
  EXPECT_DOUBLE_EQ(rig.camera.response.gamma, 2.2);
  EXPECT_EQ(rig.operator_input.backend, "none");
  EXPECT_FALSE(rig.operator_input.gpio.has_value());
}

TEST(Examples, SummaryNamesTheBenchBackendsAndChannels) {
  const std::string summary = summarize(load_example("rig.gpio-v4l2.json"));
  EXPECT_THAT(summary, HasSubstr("bench 1: Raspberry Pi relay HAT + UVC camera"));
  EXPECT_THAT(summary, HasSubstr("gpio relays on gpiochip0 (8 lines)"));
  EXPECT_THAT(summary, HasSubstr("v4l2 camera /dev/video0 at 1920x1080 YUYV"));
  EXPECT_THAT(summary, HasSubstr("N 0, NE 1, E 2, SE 3, S 4, SW 5, W 6, NW 7"));
}

}  // namespace
}  // namespace horizon::config::testing
