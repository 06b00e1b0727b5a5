// The parts of the libgpiod adapters that need no chip.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "horizon/drivers/gpio/gpio_port.hpp"

namespace horizon::drivers {
namespace {

using ::testing::ElementsAre;

TEST(GpioPortHelpers, GroupsLinesWithEqualPolarityAndBiasInOrderOfFirstAppearance) {
  GpioLineRequestConfig config;
  config.offsets = {17, 27, 22, 23, 24};
  config.active_low = {true, false, true, true, false};
  config.bias = {GpioBias::PullUp, GpioBias::PullDown, GpioBias::PullUp, GpioBias::AsIs,
                 GpioBias::PullDown};
  EXPECT_THAT(group_lines_by_settings(config),
              ElementsAre(ElementsAre(0U, 2U), ElementsAre(1U, 4U), ElementsAre(3U)));
}

TEST(GpioPortHelpers, OnePolarityIsOneGroup) {
  GpioLineRequestConfig config;
  config.offsets = {5, 6, 13};
  config.active_low = {true, true, true};
  config.bias.assign(3, GpioBias::AsIs);
  EXPECT_THAT(group_lines_by_settings(config), ElementsAre(ElementsAre(0U, 1U, 2U)));
}

TEST(GpioPortHelpers, ListsGpioChipDevicesInNumericOrder) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("horizon-gpio-devices-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  for (const char* name : {"gpiochip10", "gpiochip2", "gpiochip0", "null", "ttyS0"}) {
    std::ofstream(dir / name).put('x');
  }
  EXPECT_THAT(gpiochip_device_paths(dir.string()),
              ElementsAre((dir / "gpiochip0").string(), (dir / "gpiochip2").string(),
                          (dir / "gpiochip10").string()));
  std::filesystem::remove_all(dir);
}

TEST(GpioPortHelpers, ListsNothingForAMissingDirectory) {
  EXPECT_TRUE(gpiochip_device_paths("/nonexistent-horizon-dir").empty());
}

}  // namespace
}  // namespace horizon::drivers
