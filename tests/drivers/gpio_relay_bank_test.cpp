// The GPIO relay backend against the fake GPIO chips: the exact calls it makes
// on the chip, the electrical levels that result, and each fault.

#include "horizon/drivers/gpio/gpio_relay_bank.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cerrno>
#include <optional>

#include "fakes/fake_gpio.hpp"
#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers {
namespace {

using fakes::FakeGpio;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr unsigned kLines[] = {5, 6, 13, 16, 19, 20, 21, 26};

config::GpioRelays relays_on(const std::string& chip, bool active_low = true) {
  config::GpioRelays relays;
  relays.chip = chip;
  relays.lines.assign(std::begin(kLines), std::end(kLines));
  relays.active_low.assign(relays.lines.size(), active_low);
  return relays;
}

// The 8 lines of the Raspberry Pi's second chip, the firmware's expander.
config::GpioRelays relays_on_expander(const std::string& chip) {
  config::GpioRelays relays = relays_on(chip);
  relays.lines = {0, 1, 2, 3, 4, 5, 6, 7};
  return relays;
}

class GpioRelayBankTest : public ::testing::Test {
 protected:
  GpioRelayBankTest() {
    gpio.add_chip("gpiochip0", "pinctrl-bcm2711", 58)
        .add_chip("gpiochip1", "raspberrypi-exp-gpio", 8);
  }

  std::vector<bool> levels() {
    std::vector<bool> high;
    for (const unsigned line : kLines) {
      high.push_back(gpio.level("gpiochip0", line));
    }
    return high;
  }

  // The fault `open` throws; fails the test when there is none.
  template <typename Open>
  HardwareFault fault_of(Open&& open) {
    try {
      open();
    } catch (const HardwareFault& fault) {
      return fault;
    }
    ADD_FAILURE() << "no HardwareFault thrown";
    return HardwareFault(FaultCode::IoError, "none");
  }

  FakeGpio gpio;
};

constexpr const char* kRequestAllOff =
    "request gpiochip0 output consumer=horizond lines=5,6,13,16,19,20,21,26 "
    "active_low=1,1,1,1,1,1,1,1 initial=0,0,0,0,0,0,0,0";

TEST_F(GpioRelayBankTest, RequestsEveryLineAsAnOutputOffInOneRequestWithConsumerHorizond) {
  GpioRelayBank bank(gpio, relays_on("gpiochip0"));
  EXPECT_THAT(gpio.calls(), ElementsAre("open /dev/gpiochip0", kRequestAllOff));
  ASSERT_EQ(gpio.requests().size(), 1U);
  EXPECT_EQ(gpio.requests()[0].consumer, "horizond");
  EXPECT_EQ(gpio.requests()[0].direction, GpioDirection::Output);
  EXPECT_EQ(gpio.requests()[0].initial_values, std::vector<bool>(8, false));
  EXPECT_EQ(levels(), std::vector<bool>(8, true)) << "active-low relays rest high (off)";
  EXPECT_EQ(bank.channel_count(), 8);
}

TEST_F(GpioRelayBankTest, SwitchingOnDrivesTheChannelsLineLogicallyHighAndElectricallyLow) {
  GpioRelayBank bank(gpio, relays_on("gpiochip0"));
  bank.set(3, true);
  EXPECT_EQ(gpio.calls().back(), "set gpiochip0 5=0 6=0 13=0 16=1 19=0 20=0 21=0 26=0");
  EXPECT_FALSE(gpio.level("gpiochip0", 16)) << "line lines[3] = 16 pulled low: relay on";
  EXPECT_EQ(levels(), (std::vector<bool>{true, true, true, false, true, true, true, true}));
  bank.set(3, false);
  EXPECT_EQ(gpio.calls().back(), "set gpiochip0 5=0 6=0 13=0 16=0 19=0 20=0 21=0 26=0");
  EXPECT_TRUE(gpio.level("gpiochip0", 16));
}

TEST_F(GpioRelayBankTest, ActiveHighRelayIsDrivenHighWhenOn) {
  GpioRelayBank bank(gpio, relays_on("gpiochip0", false));
  EXPECT_EQ(levels(), std::vector<bool>(8, false));
  bank.set(0, true);
  EXPECT_TRUE(gpio.level("gpiochip0", 5));
  EXPECT_FALSE(gpio.level("gpiochip0", 6));
}

TEST_F(GpioRelayBankTest, PolarityIsRequestedPerLine) {
  config::GpioRelays relays = relays_on("gpiochip0");
  relays.active_low[1] = false;
  GpioRelayBank bank(gpio, relays);
  EXPECT_EQ(gpio.calls().back(),
            "request gpiochip0 output consumer=horizond lines=5,6,13,16,19,20,21,26 "
            "active_low=1,0,1,1,1,1,1,1 initial=0,0,0,0,0,0,0,0");
  EXPECT_TRUE(gpio.level("gpiochip0", 5));
  EXPECT_FALSE(gpio.level("gpiochip0", 6));
  bank.set(0, true);
  bank.set(1, true);
  EXPECT_FALSE(gpio.level("gpiochip0", 5));
  EXPECT_TRUE(gpio.level("gpiochip0", 6));
}

TEST_F(GpioRelayBankTest, AllOffSwitchesEveryLineOff) {
  GpioRelayBank bank(gpio, relays_on("gpiochip0"));
  bank.set(0, true);
  bank.set(7, true);
  bank.all_off();
  EXPECT_EQ(gpio.calls().back(), "set gpiochip0 5=0 6=0 13=0 16=0 19=0 20=0 21=0 26=0");
  EXPECT_EQ(levels(), std::vector<bool>(8, true));
}

TEST_F(GpioRelayBankTest, DestructionSwitchesAllOffThenReleasesTheLinesThenClosesTheChip) {
  {
    GpioRelayBank bank(gpio, relays_on("gpiochip0"));
    bank.set(2, true);
  }
  EXPECT_THAT(gpio.calls(),
              ElementsAre("open /dev/gpiochip0", kRequestAllOff,
                          "set gpiochip0 5=0 6=0 13=1 16=0 19=0 20=0 21=0 26=0",
                          "set gpiochip0 5=0 6=0 13=0 16=0 19=0 20=0 21=0 26=0",
                          "release gpiochip0 5,6,13,16,19,20,21,26", "close gpiochip0"));
  EXPECT_EQ(levels(), std::vector<bool>(8, true));
  // Released: another consumer may now take the lines.
  GpioRelayBank again(gpio, relays_on("gpiochip0"));
}

TEST_F(GpioRelayBankTest, ReadBackReturnsTheValuesReadFromTheLines) {
  GpioRelayBank bank(gpio, relays_on("gpiochip0"));
  bank.set(1, true);
  const std::optional<std::vector<bool>> state = bank.read_back();
  EXPECT_EQ(gpio.calls().back(), "get gpiochip0 5,6,13,16,19,20,21,26");
  ASSERT_TRUE(state);
  EXPECT_EQ(*state, (std::vector<bool>{false, true, false, false, false, false, false, false}));
}

TEST_F(GpioRelayBankTest, FindsTheChipByPath) {
  GpioRelayBank bank(gpio, relays_on_expander("/dev/gpiochip1"));
  EXPECT_THAT(gpio.calls(), ElementsAre("open /dev/gpiochip1", HasSubstr("request gpiochip1 ")));
}

TEST_F(GpioRelayBankTest, FindsTheChipByName) {
  GpioRelayBank bank(gpio, relays_on_expander("gpiochip1"));
  EXPECT_THAT(gpio.calls(), ElementsAre("open /dev/gpiochip0", "close gpiochip0",
                                        "open /dev/gpiochip1", HasSubstr("request gpiochip1 ")));
}

TEST_F(GpioRelayBankTest, FindsTheChipByLabel) {
  GpioRelayBank bank(gpio, relays_on_expander("raspberrypi-exp-gpio"));
  EXPECT_THAT(gpio.calls(), ElementsAre("open /dev/gpiochip0", "close gpiochip0",
                                        "open /dev/gpiochip1", HasSubstr("request gpiochip1 ")));
  EXPECT_THAT(bank.describe(), HasSubstr("gpiochip1 'raspberrypi-exp-gpio'"));
}

TEST_F(GpioRelayBankTest, RefusesALabelTwoChipsShare) {
  gpio.add_chip("gpiochip2", "raspberrypi-exp-gpio", 8);
  const HardwareFault fault =
      fault_of([&] { GpioRelayBank bank(gpio, relays_on_expander("raspberrypi-exp-gpio")); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(), HasSubstr("two GPIO chips are labelled 'raspberrypi-exp-gpio' "
                                      "(gpiochip1 and gpiochip2)"));
}

TEST_F(GpioRelayBankTest, MissingChipIsDeviceNotFoundListingTheChipsPresent) {
  const HardwareFault fault = fault_of([&] { GpioRelayBank bank(gpio, relays_on("gpiochip7")); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(), HasSubstr("no GPIO chip is named or labelled 'gpiochip7'"));
  EXPECT_THAT(fault.what(), HasSubstr("chips present: gpiochip0 'pinctrl-bcm2711' (58 lines), "
                                      "gpiochip1 'raspberrypi-exp-gpio' (8 lines)"));
  EXPECT_TRUE(gpio.requests().empty());
}

TEST_F(GpioRelayBankTest, MissingChipPathIsDeviceNotFound) {
  const HardwareFault fault =
      fault_of([&] { GpioRelayBank bank(gpio, relays_on("/dev/gpiochip9")); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(), HasSubstr("GPIO chip /dev/gpiochip9 does not exist; chips present: "
                                      "gpiochip0"));
}

TEST(GpioRelayBankWithoutChips, SaysNoChipIsPresentAtAll) {
  FakeGpio none;
  try {
    GpioRelayBank bank(none, relays_on("gpiochip0"));
    FAIL() << "opened a chip that does not exist";
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
    EXPECT_THAT(fault.what(), HasSubstr("'gpiochip0'"));
    EXPECT_THAT(fault.what(), HasSubstr("no GPIO chips are present (no /dev/gpiochip*)"));
  }
}

TEST_F(GpioRelayBankTest, MissingLineOffsetNamesTheChipTheOffsetAndTheLineCount) {
  config::GpioRelays relays = relays_on("gpiochip0");
  relays.lines[7] = 60;
  const HardwareFault fault = fault_of([&] { GpioRelayBank bank(gpio, relays); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(), HasSubstr("line 60 of GPIO chip gpiochip0 'pinctrl-bcm2711' "
                                      "(58 lines) does not exist (wanted for relay channel 7)"));
  EXPECT_THAT(fault.what(), HasSubstr("offsets 0 to 57"));
  EXPECT_THAT(gpio.calls(), ElementsAre("open /dev/gpiochip0", "close gpiochip0"));
}

TEST_F(GpioRelayBankTest, LineHeldByAnotherConsumerIsDeviceBusyNamingIt) {
  gpio.hold_line("gpiochip0", 16, "sysfs");
  const HardwareFault fault = fault_of([&] { GpioRelayBank bank(gpio, relays_on("gpiochip0")); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceBusy);
  EXPECT_THAT(fault.what(), HasSubstr("line 16 of gpiochip0 is already used by 'sysfs' "
                                      "(wanted for relay channel 3)"));
  EXPECT_THAT(gpio.calls(), ElementsAre("open /dev/gpiochip0", "close gpiochip0"));
}

TEST_F(GpioRelayBankTest, LineHoggedByTheKernelIsDeviceBusy) {
  gpio.hold_line("gpiochip0", 5, "");
  const HardwareFault fault = fault_of([&] { GpioRelayBank bank(gpio, relays_on("gpiochip0")); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceBusy);
  EXPECT_THAT(fault.what(), HasSubstr("line 5 of gpiochip0 is already used by the kernel or "
                                      "another program (no consumer name)"));
}

TEST_F(GpioRelayBankTest, LineTakenBetweenTheCheckAndTheRequestIsDeviceBusy) {
  gpio.fail_next_request("gpiochip0", EBUSY);
  const HardwareFault fault = fault_of([&] { GpioRelayBank bank(gpio, relays_on("gpiochip0")); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceBusy);
  EXPECT_THAT(fault.what(), HasSubstr("cannot request lines 5, 6, 13, 16, 19, 20, 21, 26 of "
                                      "gpiochip0 as outputs: a line is busy"));
}

TEST_F(GpioRelayBankTest, ASecondBankOnTheSameLinesSeesHorizondHoldingThem) {
  GpioRelayBank first(gpio, relays_on("gpiochip0"));
  const HardwareFault fault = fault_of([&] { GpioRelayBank bank(gpio, relays_on("gpiochip0")); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceBusy);
  EXPECT_THAT(fault.what(), HasSubstr("line 5 of gpiochip0 is already used by 'horizond'"));
}

TEST_F(GpioRelayBankTest, PermissionDeniedOnTheChipIsAnIoErrorSayingSo) {
  gpio.fail_open("gpiochip0", EACCES);
  const HardwareFault fault = fault_of([&] { GpioRelayBank bank(gpio, relays_on("gpiochip0")); });
  EXPECT_EQ(fault.code(), FaultCode::IoError);
  EXPECT_THAT(fault.what(), HasSubstr("cannot open GPIO chip /dev/gpiochip0: permission denied"));
}

TEST_F(GpioRelayBankTest, UnpluggedChipIsDeviceGoneAndDestructionStillReleases) {
  {
    GpioRelayBank bank(gpio, relays_on("gpiochip0"));
    gpio.fail_line_operations("gpiochip0", ENODEV);
    const HardwareFault fault = fault_of([&] { bank.set(0, true); });
    EXPECT_EQ(fault.code(), FaultCode::DeviceGone);
    EXPECT_THAT(fault.what(), HasSubstr("GPIO chip gpiochip0 has gone while switching relay "
                                        "channel 0 (line 5) on"));
    EXPECT_EQ(fault_of([&] { bank.read_back(); }).code(), FaultCode::DeviceGone);
  }
  EXPECT_THAT(gpio.calls(), ::testing::IsSupersetOf(
                                {"release gpiochip0 5,6,13,16,19,20,21,26", "close gpiochip0"}));
}

TEST_F(GpioRelayBankTest, OtherLineFailuresAreIoErrors) {
  GpioRelayBank bank(gpio, relays_on("gpiochip0"));
  gpio.fail_line_operations("gpiochip0", EIO);
  EXPECT_EQ(fault_of([&] { bank.all_off(); }).code(), FaultCode::IoError);
}

TEST_F(GpioRelayBankTest, ChannelOutOfRangeIsAProgrammingErrorAndSwitchesNothing) {
  GpioRelayBank bank(gpio, relays_on("gpiochip0"));
  EXPECT_THROW(bank.set(8, true), std::out_of_range);
  EXPECT_THROW(bank.set(-1, true), std::out_of_range);
  EXPECT_THAT(gpio.calls().back(), Not(HasSubstr("set ")));
}

TEST_F(GpioRelayBankTest, DescribesChipLinesAndPolarity) {
  GpioRelayBank bank(gpio, relays_on("gpiochip0"));
  EXPECT_EQ(bank.describe(),
            "GPIO relays on gpiochip0 'pinctrl-bcm2711', lines 5, 6, 13, 16, 19, 20, 21, 26 "
            "(8 channels, active-low)");
}

}  // namespace
}  // namespace horizon::drivers
