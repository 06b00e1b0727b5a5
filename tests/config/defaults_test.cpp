// A minimal config: only the required keys. Everything else takes the
// defaults documented in docs/config.md.

#include <gtest/gtest.h>

#include <algorithm>

#include "config_test_support.hpp"

namespace horizon::config::testing {
namespace {

Json minimal_config() {
  Json config = example("rig.sim.json");
  for (const char* key : {"timing", "state_dir", "api", "operator_input", "log_level"})
    config.erase(key);
  config["relays"] = {{"backend", "sim"}};
  config["camera"] = {{"backend", "sim"}};
  return config;
}

TEST(Defaults, MinimalConfigLoads) {
  const RigConfig rig = parse_rig_config(minimal_config().dump(), "minimal.json");
  EXPECT_EQ(rig.timing.lamp_settle_ms, 200);
  EXPECT_EQ(rig.timing.max_lamp_on_ms, 15000);
  EXPECT_EQ(rig.timing.max_lamps_on, 1);
  EXPECT_EQ(rig.state_dir, "/var/lib/horizond");
  EXPECT_EQ(rig.api.listen_address, "127.0.0.1");
  EXPECT_EQ(rig.api.port, 8470);
  EXPECT_EQ(rig.api.token_file, "");
  EXPECT_EQ(rig.operator_input.backend, "none");
  EXPECT_EQ(rig.log_level, "info");
  EXPECT_EQ(std::get<SimRelays>(rig.relays.params).state_file, "");
}

TEST(Defaults, CaptureDefaults) {
  const RigConfig rig = parse_rig_config(minimal_config().dump(), "minimal.json");
  EXPECT_EQ(rig.capture.checkerboard.inner_cols, 9);
  EXPECT_EQ(rig.capture.checkerboard.inner_rows, 6);
  EXPECT_DOUBLE_EQ(rig.capture.checkerboard.square_mm, 30.0);
  EXPECT_EQ(rig.capture.checkerboard_lamp, "N");
  EXPECT_EQ(rig.capture.frame_retries, 2);
  EXPECT_DOUBLE_EQ(rig.capture.max_saturated_fraction, 0.01);
  EXPECT_DOUBLE_EQ(rig.capture.min_light_over_dark, 0.002);
  EXPECT_EQ(rig.capture.prompt_timeout_s, 1800);
  EXPECT_DOUBLE_EQ(rig.capture.calibration_warn_age_h, 168.0);
  EXPECT_DOUBLE_EQ(rig.capture.bulb_life_h, 2000.0);
  EXPECT_DOUBLE_EQ(rig.capture.max_duty_cycle, 0.5);
  EXPECT_EQ(rig.capture.duty_window_s, 60);
  EXPECT_DOUBLE_EQ(rig.capture.preview_azimuth_deg, 22.5);
  EXPECT_DOUBLE_EQ(rig.capture.preview_elevation_deg, 30.0);
}

TEST(Defaults, CameraDefaults) {
  const RigConfig rig = parse_rig_config(minimal_config().dump(), "minimal.json");
  EXPECT_DOUBLE_EQ(rig.camera.exposure_us, 20000.0);
  EXPECT_DOUBLE_EQ(rig.camera.gain, 1.0);
  EXPECT_EQ(rig.camera.frames_to_average, 1);
  EXPECT_EQ(rig.camera.response.kind, ResponseKind::Linear);
  EXPECT_DOUBLE_EQ(rig.camera.black_level, 0.0);
  const auto& sim = std::get<SimCamera>(rig.camera.params);
  EXPECT_EQ(sim.scene, "small-objects");
  EXPECT_EQ(sim.width, 1600);
  EXPECT_EQ(sim.height, 1200);
  EXPECT_EQ(sim.noise, NoiseLevel::Realistic);
}

TEST(Defaults, V4l2DefaultsBesideTheRequiredSize) {
  Json config = example("rig.gpio-v4l2.json");
  config["camera"]["v4l2"] = {{"width", 640}, {"height", 480}};
  const RigConfig rig = parse_rig_config(config.dump(), "v4l2.json");
  const auto& v4l2 = std::get<V4l2Camera>(rig.camera.params);
  EXPECT_EQ(v4l2.device, "/dev/video0");
  EXPECT_EQ(v4l2.pixel_format, "YUYV");
  EXPECT_EQ(v4l2.frames_to_discard, 1);
}

TEST(Defaults, UsbHidBlockMayBeOmitted) {
  Json config = example("rig.usbrelay-libcamera.json");
  config["relays"].erase("usb-hid");
  const RigConfig rig = parse_rig_config(config.dump(), "usb.json");
  EXPECT_EQ(std::get<UsbHidRelays>(rig.relays.params).channels, 8);
}

TEST(Defaults, LampsAreReturnedInCompassOrderWhateverTheFileOrder) {
  Json config = example("rig.sim.json");
  std::reverse(config["lamps"].begin(), config["lamps"].end());
  const RigConfig rig = parse_rig_config(config.dump(), "reversed.json");
  ASSERT_EQ(rig.lamps.size(), 8u);
  for (std::size_t i = 0; i < kLampNames.size(); ++i)
    EXPECT_EQ(rig.lamps[i].name, kLampNames[i]);
}

TEST(Defaults, AcceptedVariations) {
  // Values a technician may legitimately write, each of which must load.
  const std::vector<std::vector<Edit>> variations = {
      {set("/lamps/0/position_mm", {100.0, 495.0, 495.0})},  // 11° off N: still N
      {set("/api/listen_address", "::1")},
      {set("/api/listen_address", "localhost")},
      {set("/relays/backend", "gpio"), erase("/relays/sim"),
       set("/relays/gpio", {{"chip", "gpiochip0"},
                            {"lines", {5, 6, 13, 16, 19, 20, 21, 26}},
                            {"active_low", {true, true, true, true, false, false, false, false}}})},
      {set("/camera/response", "srgb"), set("/camera/sim/noise", "none")},
      {set("/operator_input/backend", "none")},
  };
  for (const auto& edits : variations)
    EXPECT_THAT(issues_of(edited("rig.sim.json", edits)), ::testing::SizeIs(0));
}

TEST(Defaults, OperatorButtonOnAnotherChipMaySharePinNumbers) {
  EXPECT_THAT(
      issues_of(edited("rig.gpio-v4l2.json", {set("/operator_input/gpio/chip", "gpiochip1"),
                                              set("/operator_input/gpio/continue_line", 5)})),
      ::testing::SizeIs(0));
}

}  // namespace
}  // namespace horizon::config::testing
