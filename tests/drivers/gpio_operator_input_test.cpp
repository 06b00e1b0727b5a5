// The GPIO operator input against the fake GPIO chips: button presses with
// contact bounce played on a virtual clock, so every timing is exact; plus a
// few waits on the real clock for the timeout and the stop token.

#include "horizon/drivers/gpio/gpio_operator_input.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cerrno>
#include <thread>

#include "fakes/fake_gpio.hpp"
#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers {
namespace {

using namespace std::chrono_literals;
using fakes::FakeGpio;
using fakes::LevelChange;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr unsigned kContinue = 17;
constexpr unsigned kInterlock = 27;
// Electrical levels of the active-low button: pressed pulls the line low.
constexpr bool kPressed = false;
constexpr bool kReleased = true;

config::GpioOperatorInput with_interlock() {
  config::GpioOperatorInput input;
  input.chip = "gpiochip0";
  input.continue_line = kContinue;
  input.continue_active_low = true;
  input.interlock_line = kInterlock;
  input.interlock_active_low = true;
  input.debounce_ms = 30;
  return input;
}

config::GpioOperatorInput without_interlock() {
  config::GpioOperatorInput input = with_interlock();
  input.interlock_line.reset();
  return input;
}

// Contact bounce: `toggles` level changes 2 ms apart from `start`, ending at
// `settled`.
std::vector<LevelChange> bounce(std::chrono::milliseconds start, bool settled, int toggles = 5) {
  std::vector<LevelChange> changes;
  for (int i = 0; i < toggles; ++i) {
    const bool odd_from_end = (toggles - 1 - i) % 2 == 1;
    changes.push_back({start + 2ms * i, odd_from_end ? !settled : settled});
  }
  return changes;
}

std::vector<LevelChange> then(std::vector<LevelChange> first,
                              const std::vector<LevelChange>& next) {
  first.insert(first.end(), next.begin(), next.end());
  return first;
}

class GpioOperatorInputTest : public ::testing::Test {
 protected:
  GpioOperatorInputTest() {
    gpio.add_chip("gpiochip0", "pinctrl-bcm2711", 58);
    gpio.set_level("gpiochip0", kContinue, kReleased);
  }

  OperatorAnswer wait(GpioOperatorInput& input, std::chrono::milliseconds timeout,
                      std::stop_token cancel = {}) {
    return input.wait_for_continue(timeout, std::move(cancel));
  }

  FakeGpio gpio;
};

TEST_F(GpioOperatorInputTest, RequestsBothLinesAsInputsWithConsumerHorizond) {
  GpioOperatorInput input(gpio, with_interlock(), gpio.clock());
  EXPECT_THAT(gpio.calls(), ElementsAre("open /dev/gpiochip0",
                                        "request gpiochip0 input consumer=horizond lines=17,27 "
                                        "active_low=1,1 bias=up,up"));
}

TEST_F(GpioOperatorInputTest, RequestsOnlyTheContinueLineWithoutAnInterlock) {
  config::GpioOperatorInput config = without_interlock();
  config.continue_active_low = false;
  GpioOperatorInput input(gpio, config, gpio.clock());
  EXPECT_EQ(gpio.calls().back(),
            "request gpiochip0 input consumer=horizond lines=17 active_low=0 bias=down");
}

// A broken wire or an unplugged pedal must read "released" and "door open".
TEST(GpioOperatorInputUnwired, InputsRestInactiveThroughTheirPullResistors) {
  FakeGpio gpio;
  gpio.add_chip("gpiochip0", "pinctrl-bcm2711", 58);
  GpioOperatorInput input(gpio, with_interlock(), gpio.clock());
  EXPECT_TRUE(gpio.level("gpiochip0", kContinue));
  EXPECT_EQ(input.wait_for_continue(200ms, {}), OperatorAnswer::TimedOut);
  EXPECT_EQ(input.interlock_closed(), std::optional<bool>(false));

  config::GpioOperatorInput active_high = with_interlock();
  active_high.continue_line = 22;
  active_high.continue_active_low = false;
  active_high.interlock_line = 23;
  active_high.interlock_active_low = false;
  GpioOperatorInput other(gpio, active_high, gpio.clock());
  EXPECT_FALSE(gpio.level("gpiochip0", 22));
  EXPECT_EQ(other.wait_for_continue(200ms, {}), OperatorAnswer::TimedOut);
  EXPECT_EQ(other.interlock_closed(), std::optional<bool>(false));
}

TEST_F(GpioOperatorInputTest, BouncyPressCountsOnceWhenStableForTheDebounceTime) {
  GpioOperatorInput input(gpio, with_interlock(), gpio.clock());
  // Pressed at 100 ms, settled low at 108 ms; released at 400 ms, settled at 408 ms.
  gpio.script_level("gpiochip0", kContinue,
                    then(bounce(100ms, kPressed), bounce(400ms, kReleased)));
  EXPECT_EQ(wait(input, 1000ms), OperatorAnswer::Continue);
  EXPECT_GE(gpio.clock().elapsed(), 138ms);
  EXPECT_LE(gpio.clock().elapsed(), 138ms + GpioOperatorInput::kPollInterval);
  // The same press, still held and then released with bounce, is not a second one.
  EXPECT_EQ(wait(input, 1000ms), OperatorAnswer::TimedOut);
}

TEST_F(GpioOperatorInputTest, BounceShorterThanTheDebounceTimeIsNoPress) {
  GpioOperatorInput input(gpio, with_interlock(), gpio.clock());
  gpio.script_level("gpiochip0", kContinue, bounce(100ms, kReleased, 10));  // a knock: 18 ms
  EXPECT_EQ(wait(input, 500ms), OperatorAnswer::TimedOut);
}

TEST_F(GpioOperatorInputTest, PressHeldWhenTheWaitStartsDoesNotCount) {
  gpio.set_level("gpiochip0", kContinue, kPressed);
  GpioOperatorInput input(gpio, with_interlock(), gpio.clock());
  gpio.script_level("gpiochip0", kContinue, {{300ms, kReleased}});
  EXPECT_EQ(wait(input, 250ms), OperatorAnswer::TimedOut);
}

TEST_F(GpioOperatorInputTest, PressHeldWhenTheWaitStartsCountsAfterReleaseAndPressAgain) {
  gpio.set_level("gpiochip0", kContinue, kPressed);
  GpioOperatorInput input(gpio, with_interlock(), gpio.clock());
  gpio.script_level("gpiochip0", kContinue, {{100ms, kReleased}, {300ms, kPressed}});
  EXPECT_EQ(wait(input, 1000ms), OperatorAnswer::Continue);
  EXPECT_GE(gpio.clock().elapsed(), 330ms);
  EXPECT_LE(gpio.clock().elapsed(), 330ms + GpioOperatorInput::kPollInterval);
}

TEST_F(GpioOperatorInputTest, ReleaseShorterThanTheDebounceTimeDoesNotArmAHeldPress) {
  gpio.set_level("gpiochip0", kContinue, kPressed);
  GpioOperatorInput input(gpio, with_interlock(), gpio.clock());
  gpio.script_level("gpiochip0", kContinue, {{100ms, kReleased}, {120ms, kPressed}});
  EXPECT_EQ(wait(input, 500ms), OperatorAnswer::TimedOut);
}

TEST_F(GpioOperatorInputTest, ActiveHighButtonIsPressedWhenHigh) {
  config::GpioOperatorInput config = without_interlock();
  config.continue_active_low = false;
  gpio.set_level("gpiochip0", kContinue, false);
  GpioOperatorInput input(gpio, config, gpio.clock());
  gpio.script_level("gpiochip0", kContinue, {{50ms, true}});
  EXPECT_EQ(wait(input, 1000ms), OperatorAnswer::Continue);
  EXPECT_GE(gpio.clock().elapsed(), 80ms);
}

TEST_F(GpioOperatorInputTest, TimesOutAtTheTimeout) {
  GpioOperatorInput input(gpio, with_interlock(), gpio.clock());
  EXPECT_EQ(wait(input, 250ms), OperatorAnswer::TimedOut);
  EXPECT_GE(gpio.clock().elapsed(), 250ms);
  EXPECT_LE(gpio.clock().elapsed(), 250ms + GpioOperatorInput::kPollInterval);
}

TEST_F(GpioOperatorInputTest, StopTokenCancelsWithinOnePollInterval) {
  GpioOperatorInput input(gpio, with_interlock(), gpio.clock());
  std::stop_source stop;
  gpio.clock().at(151ms, [&] { stop.request_stop(); });
  EXPECT_EQ(wait(input, 10s, stop.get_token()), OperatorAnswer::Cancelled);
  EXPECT_GE(gpio.clock().elapsed(), 151ms);
  EXPECT_LE(gpio.clock().elapsed(), 151ms + GpioOperatorInput::kPollInterval);
}

TEST_F(GpioOperatorInputTest, StopRequestedBeforeTheWaitReturnsAtOnce) {
  GpioOperatorInput input(gpio, with_interlock(), gpio.clock());
  std::stop_source stop;
  stop.request_stop();
  EXPECT_EQ(wait(input, 10s, stop.get_token()), OperatorAnswer::Cancelled);
  EXPECT_EQ(gpio.clock().sleeps(), 0);
}

TEST_F(GpioOperatorInputTest, InterlockClosedWhenItsLineIsActive) {
  GpioOperatorInput input(gpio, with_interlock(), gpio.clock());
  gpio.set_level("gpiochip0", kInterlock, false);  // active-low switch closed to ground
  EXPECT_EQ(input.interlock_closed(), std::optional<bool>(true));
  EXPECT_EQ(gpio.calls().back(), "get gpiochip0 17,27");
  gpio.set_level("gpiochip0", kInterlock, true);  // door open: the pull-up wins
  EXPECT_EQ(input.interlock_closed(), std::optional<bool>(false));
}

TEST_F(GpioOperatorInputTest, InterlockAbsentIsNulloptWithoutReadingAnything) {
  GpioOperatorInput input(gpio, without_interlock(), gpio.clock());
  EXPECT_EQ(input.interlock_closed(), std::nullopt);
  EXPECT_THAT(gpio.calls().back(), HasSubstr("request "));
}

TEST_F(GpioOperatorInputTest, DestructionReleasesTheLinesThenClosesTheChip) {
  { GpioOperatorInput input(gpio, with_interlock(), gpio.clock()); }
  EXPECT_THAT(gpio.calls(), ElementsAre("open /dev/gpiochip0", HasSubstr("request "),
                                        "release gpiochip0 17,27", "close gpiochip0"));
}

TEST_F(GpioOperatorInputTest, MissingContinueLineIsDeviceNotFoundNamingIt) {
  config::GpioOperatorInput config = with_interlock();
  config.continue_line = 58;
  try {
    GpioOperatorInput input(gpio, config, gpio.clock());
    FAIL() << "requested a line the chip does not have";
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
    EXPECT_THAT(fault.what(), HasSubstr("line 58 of GPIO chip gpiochip0 'pinctrl-bcm2711' "
                                        "(58 lines) does not exist (wanted for the continue "
                                        "button)"));
  }
}

TEST_F(GpioOperatorInputTest, BusyInterlockLineIsDeviceBusyNamingTheConsumer) {
  gpio.hold_line("gpiochip0", kInterlock, "gpio-keys");
  try {
    GpioOperatorInput input(gpio, with_interlock(), gpio.clock());
    FAIL() << "requested a line another consumer holds";
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::DeviceBusy);
    EXPECT_THAT(fault.what(), HasSubstr("line 27 of gpiochip0 is already used by 'gpio-keys' "
                                        "(wanted for the door interlock)"));
  }
  EXPECT_TRUE(gpio.requests().empty());
}

TEST_F(GpioOperatorInputTest, ChipGoneWhileWaitingIsDeviceGone) {
  GpioOperatorInput input(gpio, with_interlock(), gpio.clock());
  gpio.clock().at(40ms, [&] { gpio.fail_line_operations("gpiochip0", ENODEV); });
  try {
    wait(input, 1000ms);
    FAIL() << "the wait went on without its chip";
  } catch (const HardwareFault& fault) {
    EXPECT_EQ(fault.code(), FaultCode::DeviceGone);
    EXPECT_THAT(fault.what(), HasSubstr("GPIO chip gpiochip0 has gone while waiting for the "
                                        "continue button"));
  }
}

TEST_F(GpioOperatorInputTest, DescribesChipLinesAndDebounce) {
  GpioOperatorInput input(gpio, with_interlock(), gpio.clock());
  EXPECT_EQ(input.describe(),
            "GPIO operator input on gpiochip0 'pinctrl-bcm2711': continue on line 17, interlock "
            "on line 27, debounce 30 ms");
}

// On the real clock: generous bounds, no performance claims.
TEST_F(GpioOperatorInputTest, RealClockTimeoutIsHonoured) {
  GpioOperatorInput input(gpio, with_interlock());
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(wait(input, 60ms), OperatorAnswer::TimedOut);
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_GE(waited, 60ms);
  EXPECT_LT(waited, 5s);
}

TEST_F(GpioOperatorInputTest, RealClockStopFromAnotherThreadEndsTheWait) {
  GpioOperatorInput input(gpio, with_interlock());
  std::stop_source stop;
  std::jthread canceller([&] {
    std::this_thread::sleep_for(50ms);
    stop.request_stop();
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(wait(input, 60s, stop.get_token()), OperatorAnswer::Cancelled);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 5s);
}

}  // namespace
}  // namespace horizon::drivers
