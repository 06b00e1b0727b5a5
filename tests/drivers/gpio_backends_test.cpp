// The GPIO factory functions on the real libgpiod: this machine has no GPIO
// chips, so they must fail at once, naming the chip. On a machine that has the
// chip the tests skip, loudly.

#include "horizon/drivers/gpio_backends.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "horizon/config/load.hpp"
#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/registry.hpp"

namespace horizon::drivers {
namespace {

using ::testing::HasSubstr;

config::GpioRelays relays_on(const std::string& chip) {
  config::GpioRelays relays;
  relays.chip = chip;
  relays.lines = {5, 6};
  relays.active_low = {true, true};
  return relays;
}

void skip_if_machine_has(const std::string& path) {
  if (std::filesystem::exists(path)) {
    GTEST_SKIP() << path << " exists here: this test needs a machine without it";
  }
}

TEST(GpioBackends, RelayBankOnAMachineWithoutTheChipIsDeviceNotFoundNamingIt) {
  skip_if_machine_has("/dev/gpiochip0");
  try {
    open_gpio_relay_bank(relays_on("gpiochip0"));
    FAIL() << "opened gpiochip0";
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
    EXPECT_THAT(fault.what(), HasSubstr("'gpiochip0'"));
  }
}

TEST(GpioBackends, RelayBankOnAMissingPathIsDeviceNotFoundNamingIt) {
  const std::string path = "/dev/gpiochip-horizon-test-absent";
  skip_if_machine_has(path);
  try {
    open_gpio_relay_bank(relays_on(path));
    FAIL() << "opened " << path;
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
    EXPECT_THAT(fault.what(), HasSubstr("GPIO chip " + path + " does not exist"));
  }
}

// libgpiod checks that the device is a GPIO chip before using it.
TEST(GpioBackends, RelayBankOnADeviceThatIsNoGpioChipIsDeviceNotFound) {
  try {
    open_gpio_relay_bank(relays_on("/dev/null"));
    FAIL() << "used /dev/null as a GPIO chip";
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound) << fault.what();
    EXPECT_THAT(fault.what(), HasSubstr("GPIO chip /dev/null is not a GPIO chip"));
  }
}

TEST(GpioBackends, OperatorInputOnAMachineWithoutTheChipIsDeviceNotFoundNamingIt) {
  skip_if_machine_has("/dev/gpiochip0");
  config::GpioOperatorInput input;
  input.chip = "gpiochip0";
  input.continue_line = 17;
  try {
    open_gpio_operator_input(input);
    FAIL() << "opened gpiochip0";
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
    EXPECT_THAT(fault.what(), HasSubstr("'gpiochip0'"));
  }
}

TEST(GpioBackends, ExampleGpioRigFailsAtStartUpNamingTheConfigPathAndTheChip) {
  skip_if_machine_has("/dev/gpiochip0");
  std::ifstream file(std::string(HORIZON_SOURCE_DIR) + "/config/rig.gpio-v4l2.json");
  std::stringstream text;
  text << file.rdbuf();
  const config::RigConfig rig = config::parse_rig_config(text.str(), "rig.gpio-v4l2.json");
  try {
    open_relay_bank(rig, "rig.gpio-v4l2.json");
    FAIL() << "opened the example rig's GPIO relays";
  } catch (const StartupError& error) {
    EXPECT_EQ(error.code(), FaultCode::DeviceNotFound);
    EXPECT_EQ(error.json_path(), "relays.gpio.chip");
    EXPECT_THAT(error.what(), HasSubstr("rig.gpio-v4l2.json: relays.gpio.chip: "));
    EXPECT_THAT(error.what(), HasSubstr("'gpiochip0'"));
  }
}

}  // namespace
}  // namespace horizon::drivers
