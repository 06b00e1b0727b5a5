// The registry: backends by name from the rig config, failing at start-up with
// the config path and the device when a device is missing.

#include "horizon/drivers/registry.hpp"

#include <gtest/gtest.h>

#include "horizon/config/load.hpp"
#include "horizon/sim/sim_camera.hpp"
#include "horizon/sim/sim_relay_bank.hpp"

namespace horizon::drivers {
namespace {

config::RigConfig example(const std::string& name) {
  config::RigConfig rig =
      config::load_rig_config(std::string(HORIZON_SOURCE_DIR) + "/config/" + name);
  if (auto* sim = std::get_if<config::SimRelays>(&rig.relays.params)) {
    sim->state_file.clear();  // never the shared /tmp file of the example
  }
  return rig;
}

TEST(Registry, BuildsTheSimBackendsOfTheSimRig) {
  config::RigConfig rig = example("rig.sim.json");
  rig.operator_input.backend = "sim";
  SimRigOverrides small;
  small.size = cv::Size(160, 120);
  const RigBackends backends = open_rig_backends(rig, "rig.sim.json", small);
  ASSERT_NE(backends.sim_bench, nullptr);
  ASSERT_NE(dynamic_cast<sim::SimRelayBank*>(backends.relays.get()), nullptr);
  ASSERT_NE(dynamic_cast<sim::SimCamera*>(backends.camera.get()), nullptr);
  ASSERT_NE(backends.operator_input, nullptr);
  EXPECT_EQ(backends.relays->channel_count(), 8);
  // Opened and configured from the config, so it captures at once.
  EXPECT_EQ(backends.camera->settings().exposure_us, rig.camera.exposure_us);
  const Frame frame = backends.camera->capture(std::chrono::seconds(5));
  EXPECT_EQ(frame.image.size(), cv::Size(160, 120));
}

TEST(Registry, NoOperatorInputForBackendNone) {
  config::RigConfig rig = example("rig.sim.json");
  rig.operator_input.backend = "none";
  SimRigOverrides small;
  small.size = cv::Size(80, 60);
  EXPECT_EQ(open_rig_backends(rig, "rig.sim.json", small).operator_input, nullptr);
}

TEST(Registry, CameraSettingsComeFromTheConfig) {
  const config::RigConfig rig = example("rig.gpio-v4l2.json");
  const CameraSettings settings = camera_settings_of(rig.camera);
  EXPECT_EQ(settings.exposure_us, 33000.0);
  EXPECT_EQ(settings.gain, 1.0);
  EXPECT_EQ(settings.width, 1920);
  EXPECT_EQ(settings.height, 1080);
  EXPECT_EQ(settings.pixel_format, "YUYV");
}

// No machine the tests run on has GPIO chips, USB relay boards or cameras: the
// example rigs for real benches must stop at once, naming the config and the
// JSON path of the device.
void expect_startup_error(const std::string& config_name, const std::string& json_path) {
  const config::RigConfig rig = example(config_name);
  try {
    open_rig_backends(rig, config_name);
    FAIL() << config_name << " opened without its hardware";
  } catch (const StartupError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind(config_name + ": " + json_path + ": ", 0), 0U) << message;
    EXPECT_EQ(error.json_path(), json_path);
  }
}

TEST(Registry, TheGpioV4l2RigFailsNamingTheMissingDevice) {
  expect_startup_error("rig.gpio-v4l2.json", "camera.v4l2.device");
}

TEST(Registry, TheUsbLibcameraRigFailsNamingTheMissingDevice) {
  expect_startup_error("rig.usbrelay-libcamera.json", "camera.libcamera.camera_id");
}

TEST(Registry, RelaysAloneOpenWithoutACamera) {
  expect_startup_error("rig.gpio-v4l2.json", "camera.v4l2.device");
  const config::RigConfig rig = example("rig.gpio-v4l2.json");
  try {
    open_relay_bank(rig, "rig.gpio-v4l2.json");
    FAIL() << "no GPIO chip here";
  } catch (const StartupError& error) {
    EXPECT_EQ(error.json_path(), "relays.gpio.chip");
  }
  const config::RigConfig usb = example("rig.usbrelay-libcamera.json");
  try {
    open_relay_bank(usb, "rig.usbrelay-libcamera.json");
    FAIL() << "no USB relay board here";
  } catch (const StartupError& error) {
    EXPECT_EQ(error.json_path(), "relays.usb-hid.serial");
  }
}

TEST(Registry, SimRelaysAloneNeedNoBench) {
  const config::RigConfig rig = example("rig.sim.json");
  const std::unique_ptr<RelayBank> relays = open_relay_bank(rig, "rig.sim.json");
  relays->set(3, true);
  EXPECT_EQ(relays->read_back().value().at(3), true);
  relays->all_off();
}

}  // namespace
}  // namespace horizon::drivers
