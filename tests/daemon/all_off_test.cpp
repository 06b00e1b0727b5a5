// The all-off that `horizond --all-off` and the lamp guardian share: every
// channel off through a lamp guard, a busy relay device tried again for a
// moment (the process that held it may be dying), any other fault at once;
// on the sim board and on the GPIO backend over the fake chips.

#include "horizon/daemon/all_off/all_off.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "fakes/fake_gpio.hpp"
#include "horizon/config/load.hpp"
#include "horizon/drivers/gpio/gpio_relay_bank.hpp"
#include "horizon/drivers/registry.hpp"
#include "horizon/drivers/sim_rig.hpp"
#include "horizon/sim/sim_relay_bank.hpp"
#include "routes_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

using namespace std::chrono_literals;

class AllOff : public ::testing::Test {
 protected:
  AllOff() : rig_(small_sim_rig(dir_.path())) {
    sim::SimRelayBank board(drivers::sim_relay_params(rig_));
    board.set(2, true);  // lamp E left on, as a killed daemon leaves it
  }

  std::vector<bool> contacts() const { return sim::read_relay_state(dir_ / "relays.state"); }

  // Throws `code` the first `failures` times, then opens the sim board.
  RelayOpener failing(drivers::FaultCode code, int failures) {
    return [this, code, failures]() -> std::unique_ptr<drivers::RelayBank> {
      if (++opened_ <= failures) {
        throw drivers::StartupError(
            "rig.json", "relays.gpio.chip",
            drivers::HardwareFault(code, "line 5 of gpiochip0 is held by 'horizond'"));
      }
      return std::make_unique<sim::SimRelayBank>(drivers::sim_relay_params(rig_));
    };
  }

  int run(const RelayOpener& open, BusyRetry retry = {std::chrono::seconds(10), 1ms}) {
    return switch_every_lamp_off(rig_, "rig.json", open, out_, err_, retry);
  }

  ScratchDir dir_{"horizon-all-off-test"};
  config::RigConfig rig_;
  int opened_ = 0;
  std::ostringstream out_;
  std::ostringstream err_;
};

TEST_F(AllOff, SwitchesEveryChannelOffAndSaysSo) {
  ASSERT_EQ(contacts()[2], true);
  EXPECT_EQ(run(failing(drivers::FaultCode::DeviceBusy, 0)), kAllOff) << err_.str();
  EXPECT_EQ(contacts(), std::vector<bool>(8, false));
  EXPECT_NE(out_.str().find("lamp E (channel 2): off, read back off"), std::string::npos)
      << out_.str();
}

TEST_F(AllOff, TriesABusyDeviceAgainUntilItIsFree) {
  EXPECT_EQ(run(failing(drivers::FaultCode::DeviceBusy, 3)), kAllOff) << err_.str();
  EXPECT_EQ(opened_, 4);
  EXPECT_EQ(contacts(), std::vector<bool>(8, false));
  EXPECT_NE(err_.str().find("the relays are busy"), std::string::npos) << err_.str();
}

TEST_F(AllOff, GivesUpOnADeviceStillBusyAfterItsWindow) {
  EXPECT_EQ(run(failing(drivers::FaultCode::DeviceBusy, 1000000), {50ms, 5ms}), kAllOffDeviceFault);
  EXPECT_GT(opened_, 1);
  EXPECT_EQ(contacts()[2], true) << "nothing could switch it";
  EXPECT_NE(err_.str().find("cannot switch the lamps off: rig.json: relays.gpio.chip: line 5"),
            std::string::npos)
      << err_.str();
}

TEST_F(AllOff, DoesNotRetryAMissingDevice) {
  EXPECT_EQ(run(failing(drivers::FaultCode::DeviceNotFound, 1000000)), kAllOffDeviceFault);
  EXPECT_EQ(opened_, 1);
  EXPECT_EQ(err_.str().find("busy"), std::string::npos) << err_.str();
}

// The real GPIO backend over the fake chips (tests/drivers/fakes): a line the
// dying horizond still holds makes the request DeviceBusy, as the kernel
// does; the all-off waits until it is released, then drives every line off.
TEST(AllOffOnGpio, WaitsForALineADyingDaemonStillHolds) {
  const config::RigConfig rig = config::load_rig_config(std::filesystem::path(HORIZON_SOURCE_DIR) /
                                                        "config" / "rig.gpio-v4l2.json");
  const auto& lines = std::get<config::GpioRelays>(rig.relays.params);
  drivers::fakes::FakeGpio gpio;
  gpio.add_chip("gpiochip0", "pinctrl-bcm2711", 58);
  gpio.hold_line("gpiochip0", 16, "horizond");
  int opened = 0;
  const RelayOpener open = [&]() -> std::unique_ptr<drivers::RelayBank> {
    if (++opened == 3) {
      gpio.chip("gpiochip0").lines[16].held_by_other = false;  // the daemon's files closed
    }
    return std::make_unique<drivers::GpioRelayBank>(gpio, lines);
  };
  std::ostringstream out;
  std::ostringstream err;
  EXPECT_EQ(switch_every_lamp_off(rig, "rig.json", open, out, err, {10s, 1ms}), kAllOff)
      << err.str();
  EXPECT_EQ(opened, 3);
  EXPECT_NE(err.str().find("the relays are busy (line 16 of gpiochip0 is already used by "
                           "'horizond'"),
            std::string::npos)
      << err.str();
  const std::vector<std::string>& calls = gpio.calls();
  EXPECT_NE(
      std::find(calls.begin(), calls.end(), "set gpiochip0 5=0 6=0 13=0 16=0 19=0 20=0 21=0 26=0"),
      calls.end());
  EXPECT_EQ(calls.back(), "close gpiochip0") << "released again for the next horizond";
}

}  // namespace
}  // namespace horizon::daemon::testing
