// The lamp guard over the sim relay bank: every assertion on time reads the
// bank's own switching log, i.e. when the board saw each command.

#include "horizon/drivers/lamp_guard.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <thread>

#include "fakes/shared_relay_bank.hpp"
#include "horizon/drivers/sim_rig.hpp"
#include "horizon/sim/sim_operator_input.hpp"

namespace horizon::drivers {
namespace {

using std::chrono::milliseconds;
using std::chrono::steady_clock;
using ::testing::HasSubstr;

LampGuardSettings settings(milliseconds max_on = milliseconds(15000), int max_lamps_on = 1) {
  LampGuardSettings out = lamp_guard_settings(default_sim_rig_config());
  out.max_on_time = max_on;
  out.max_lamps_on = max_lamps_on;
  return out;
}

std::vector<bool> all_off_state() {
  return std::vector<bool>(8, false);
}

// Polls `done` until it holds or `timeout` passes; returns whether it held.
template <typename Done>
bool eventually(Done done, milliseconds timeout = milliseconds(2000)) {
  const auto deadline = steady_clock::now() + timeout;
  while (!done()) {
    if (steady_clock::now() > deadline) {
      return false;
    }
    std::this_thread::sleep_for(milliseconds(1));
  }
  return true;
}

// The first command to `channel` with value `on` at or after `from` in the log.
std::optional<sim::RelaySwitch> first_switch(const std::vector<sim::RelaySwitch>& log, int channel,
                                             bool on, steady_clock::time_point from = {}) {
  for (const sim::RelaySwitch& entry : log) {
    if (entry.channel == channel && entry.on == on && entry.time >= from) {
      return entry;
    }
  }
  return std::nullopt;
}

long long ms_between(steady_clock::time_point from, steady_clock::time_point to) {
  return std::chrono::duration_cast<milliseconds>(to - from).count();
}

class FaultCatcher {
 public:
  GuardFaultCallback callback() {
    return [this](const HardwareFault& fault) {
      const std::lock_guard lock(mutex_);
      faults_.push_back(fault);
    };
  }
  std::vector<HardwareFault> faults() const {
    const std::lock_guard lock(mutex_);
    return faults_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<HardwareFault> faults_;
};

class LampGuardTest : public ::testing::Test {
 protected:
  std::shared_ptr<sim::SimRelayBank> sim_ =
      std::make_shared<sim::SimRelayBank>(sim::SimRelayParams{});

  // A bank for the guard to own; the test keeps the sim bank behind it.
  std::unique_ptr<fakes::SharedRelayBank> bank() {
    return std::make_unique<fakes::SharedRelayBank>(sim_);
  }
};

template <typename Call>
HardwareFault fault_of(Call call) {
  try {
    call();
  } catch (const HardwareFault& fault) {
    return fault;
  }
  ADD_FAILURE() << "no HardwareFault thrown";
  return HardwareFault(FaultCode::IoError, "none");
}

// ---- start and stop ---------------------------------------------------------

TEST_F(LampGuardTest, SwitchesEverythingOffAtConstructionAndLogsIt) {
  LampGuard guard(bank(), settings());
  EXPECT_EQ(sim_->contacts(), all_off_state());
  const std::vector<LampSwitchRecord> log = guard.switch_log();
  ASSERT_EQ(log.size(), 8U);
  for (int channel = 0; channel < 8; ++channel) {
    EXPECT_EQ(log[static_cast<std::size_t>(channel)].channel, channel);
    EXPECT_FALSE(log[static_cast<std::size_t>(channel)].on);
    EXPECT_EQ(log[static_cast<std::size_t>(channel)].reason, "start-up");
  }
  EXPECT_EQ(log[1].lamp, "NE");
}

TEST(LampGuardStartUp, SwitchesOffTheLampsAKilledProcessLeftOn) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("lamp-guard-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  sim::SimRelayParams params;
  params.state_file = dir / "relays.state";
  {
    // A process that switched NE and W on and was killed: nothing switched them off.
    sim::SimRelayBank killed(params);
    killed.set(1, true);
    killed.set(6, true);
  }
  ASSERT_EQ(sim::read_relay_state(params.state_file)[6], true);
  auto restarted = std::make_unique<sim::SimRelayBank>(params);
  ASSERT_TRUE(restarted->contacts()[1]) << "the board still has the lamp on";
  sim::SimRelayBank* board = restarted.get();
  LampGuard guard(std::move(restarted), settings());
  EXPECT_EQ(board->contacts(), all_off_state());
  EXPECT_EQ(sim::read_relay_state(params.state_file), all_off_state());
  std::filesystem::remove_all(dir);
}

TEST_F(LampGuardTest, RefusesToStartWhenARelayReadsBackOnAfterAllOff) {
  sim_->set(3, true);
  sim_->stick(3);  // a welded contact
  const HardwareFault fault = fault_of([&] { LampGuard guard(bank(), settings()); });
  EXPECT_EQ(fault.code(), FaultCode::ReadBackMismatch);
  EXPECT_THAT(fault.what(), HasSubstr("lamp SE (channel 3) still reads on"));
  EXPECT_THAT(fault.what(), HasSubstr("stuck or welded"));
}

TEST_F(LampGuardTest, DestructionSwitchesEverythingOff) {
  {
    LampGuard guard(bank(), settings());
    guard.switch_on(5);
    ASSERT_TRUE(sim_->contacts()[5]);
  }
  EXPECT_EQ(sim_->contacts(), all_off_state());
  const std::vector<sim::RelaySwitch> log = sim_->log();
  const auto on = first_switch(log, 5, true);
  ASSERT_TRUE(on);
  EXPECT_TRUE(first_switch(log, 5, false, on->time)) << "switched off after it went on";
}

TEST_F(LampGuardTest, AnExceptionMidSequenceLeavesEverythingOff) {
  auto capture_that_fails = [&] {
    LampGuard guard(bank(), settings());
    guard.switch_on(2);
    throw std::runtime_error("the capture failed half-way");
  };
  EXPECT_THROW(capture_that_fails(), std::runtime_error);
  EXPECT_EQ(sim_->contacts(), all_off_state());
}

TEST_F(LampGuardTest, DestructionDoesNotThrowWhenTheBoardIsGone) {
  auto guard = std::make_unique<LampGuard>(bank(), settings());
  guard->switch_on(0);
  sim_->unplug();
  EXPECT_NO_THROW(guard.reset());
}

// ---- lamps at once ----------------------------------------------------------

TEST_F(LampGuardTest, RefusesASecondLampAndKeepsTheFirstOn) {
  LampGuard guard(bank(), settings());
  guard.switch_on(0);
  const HardwareFault fault = fault_of([&] { guard.switch_on(1); });
  EXPECT_EQ(fault.code(), FaultCode::LampLimit);
  EXPECT_THAT(fault.what(), HasSubstr("cannot switch on lamp NE (channel 1)"));
  EXPECT_THAT(fault.what(), HasSubstr("lamp N (channel 0) is already on"));
  EXPECT_THAT(fault.what(), HasSubstr("at most 1 lamp may be on at once (timing.max_lamps_on)"));
  EXPECT_TRUE(sim_->contacts()[0]);
  EXPECT_FALSE(sim_->contacts()[1]);
  EXPECT_FALSE(first_switch(sim_->log(), 1, true)) << "the board never saw the refused command";
  EXPECT_EQ(guard.channels_on(), std::vector<int>{0});
}

TEST_F(LampGuardTest, AllowsAsManyLampsAsConfiguredAndNamesThemWhenRefusing) {
  LampGuard guard(bank(), settings(milliseconds(15000), 2));
  guard.switch_on(0);
  guard.switch_on(4);
  const HardwareFault fault = fault_of([&] { guard.switch_on(7); });
  EXPECT_EQ(fault.code(), FaultCode::LampLimit);
  EXPECT_THAT(fault.what(), HasSubstr("lamp N (channel 0), lamp S (channel 4) are already on"));
  EXPECT_EQ(guard.channels_on(), (std::vector<int>{0, 4}));
}

TEST_F(LampGuardTest, SwitchingOnALampThatIsOnIsNotASecondLamp) {
  LampGuard guard(bank(), settings());
  guard.switch_on(3);
  EXPECT_NO_THROW(guard.switch_on(3));
  guard.switch_off(3);
  EXPECT_NO_THROW(guard.switch_on(4)) << "a lamp switched off frees its place";
}

TEST_F(LampGuardTest, AChannelOutsideTheBankIsMisuse) {
  LampGuard guard(bank(), settings());
  EXPECT_THROW(guard.switch_on(8), std::out_of_range);
  EXPECT_THROW(guard.switch_off(-1), std::out_of_range);
}

// ---- on-time ----------------------------------------------------------------

TEST_F(LampGuardTest, SwitchesOffALampTheCallerForgotWithinTheOnTimeLimit) {
  FaultCatcher catcher;
  LampGuard guard(bank(), settings(milliseconds(200)), {}, catcher.callback());
  guard.switch_on(3);  // and the caller hangs
  ASSERT_TRUE(eventually([&] { return !catcher.faults().empty(); }));

  const std::vector<sim::RelaySwitch> log = sim_->log();
  const auto on = first_switch(log, 3, true);
  ASSERT_TRUE(on);
  const auto off = first_switch(log, 3, false, on->time);
  ASSERT_TRUE(off);
  EXPECT_GE(ms_between(on->time, off->time), 200);
  EXPECT_LE(ms_between(on->time, off->time), 250);
  EXPECT_EQ(sim_->contacts(), all_off_state());

  ASSERT_EQ(catcher.faults().size(), 1U);
  EXPECT_EQ(catcher.faults()[0].code(), FaultCode::OnTimeExceeded);
  EXPECT_THAT(catcher.faults()[0].what(), HasSubstr("lamp SE (channel 3) was on for 2"));
  EXPECT_THAT(catcher.faults()[0].what(), HasSubstr("200 ms limit (timing.max_lamp_on_ms)"));
  ASSERT_TRUE(guard.pending_fault());
  EXPECT_TRUE(guard.channels_on().empty());
  EXPECT_EQ(guard.switch_log().back().reason, "on-time limit");
}

TEST_F(LampGuardTest, TheNextCallThrowsTheOnTimeFaultOnce) {
  LampGuard guard(bank(), settings(milliseconds(100)));
  guard.switch_on(6);
  ASSERT_TRUE(eventually([&] { return guard.pending_fault().has_value(); }));
  const HardwareFault fault = fault_of([&] { guard.switch_off(6); });
  EXPECT_EQ(fault.code(), FaultCode::OnTimeExceeded);
  EXPECT_THAT(fault.what(), HasSubstr("lamp W (channel 6) was on for"));
  EXPECT_FALSE(guard.pending_fault());
  EXPECT_NO_THROW(guard.switch_on(6)) << "reported once, then the guard works again";
}

TEST_F(LampGuardTest, EachLampHasItsOwnDeadline) {
  LampGuard guard(bank(), settings(milliseconds(300), 2));
  guard.switch_on(0);
  std::this_thread::sleep_for(milliseconds(100));
  guard.switch_on(1);
  ASSERT_TRUE(eventually([&] { return guard.pending_fault().has_value(); }));
  const std::vector<sim::RelaySwitch> log = sim_->log();
  const auto first_on = first_switch(log, 0, true);
  ASSERT_TRUE(first_on);
  const auto off = first_switch(log, 0, false, first_on->time);
  ASSERT_TRUE(off);
  // The earliest deadline trips, not a poll tick: 300 ms after the first lamp.
  EXPECT_GE(ms_between(first_on->time, off->time), 300);
  EXPECT_LE(ms_between(first_on->time, off->time), 350);
  EXPECT_THAT(guard.pending_fault()->what(), HasSubstr("lamp N (channel 0) was on for"));
}

TEST_F(LampGuardTest, ALampSwitchedOffInTimeRaisesNoFault) {
  FaultCatcher catcher;
  LampGuard guard(bank(), settings(milliseconds(150)), {}, catcher.callback());
  guard.switch_on(2);
  guard.switch_off(2);
  std::this_thread::sleep_for(milliseconds(300));
  EXPECT_TRUE(catcher.faults().empty());
  EXPECT_FALSE(guard.pending_fault());
}

// ---- interlock --------------------------------------------------------------

TEST_F(LampGuardTest, RefusesALampWhileTheInterlockIsOpen) {
  sim::SimOperatorInput door(false);
  LampGuard guard(bank(), settings(), interlock_of(&door));
  const HardwareFault fault = fault_of([&] { guard.switch_on(0); });
  EXPECT_EQ(fault.code(), FaultCode::Interlock);
  EXPECT_THAT(fault.what(),
              HasSubstr("cannot switch on lamp N (channel 0): the interlock is open"));
  EXPECT_FALSE(first_switch(sim_->log(), 0, true));
  door.set_interlock(true);
  EXPECT_NO_THROW(guard.switch_on(0));
}

// ---- lock-out (horizond's lamp guardian gone) -------------------------------

TEST_F(LampGuardTest, ALockOutSwitchesTheLampOffAtOnceAndFailsItsJob) {
  LampGuard guard(bank(), settings());
  guard.switch_on(3);
  const steady_clock::time_point locked = steady_clock::now();
  guard.lock_out("the lamp guardian is gone");
  // At once, on the caller's thread: no timer, no poll.
  const std::optional<sim::RelaySwitch> off = first_switch(sim_->log(), 3, false, locked);
  ASSERT_TRUE(off);
  EXPECT_EQ(sim_->contacts(), all_off_state());
  EXPECT_TRUE(guard.channels_on().empty());
  // The job that lit it learns at its next call, with the reason.
  const HardwareFault fault = fault_of([&] { guard.switch_off(3); });
  EXPECT_EQ(fault.code(), FaultCode::LockedOut);
  EXPECT_THAT(fault.what(), HasSubstr("the lamp guardian is gone while lamp SE (channel 3) is on"));
  EXPECT_EQ(guard.switch_log().back().reason, "locked out");
}

TEST_F(LampGuardTest, ALockOutRefusesEveryLampForGood) {
  LampGuard guard(bank(), settings());
  guard.lock_out("the lamp guardian is gone");
  guard.lock_out("a later reason");
  EXPECT_EQ(guard.locked_out(), "the lamp guardian is gone") << "the first reason stays";
  EXPECT_NO_THROW(guard.check()) << "no lamp was on: nothing to fail";
  for (int attempt = 0; attempt < 2; ++attempt) {
    const HardwareFault fault = fault_of([&] { guard.switch_on(0); });
    EXPECT_EQ(fault.code(), FaultCode::LockedOut);
    EXPECT_THAT(fault.what(),
                HasSubstr("cannot switch on lamp N (channel 0): the lamp guardian is gone"));
  }
  EXPECT_FALSE(first_switch(sim_->log(), 0, true));
  EXPECT_STREQ(fault_code_name(FaultCode::LockedOut), "locked_out");
}

TEST_F(LampGuardTest, AnInterlockThatCannotBeReadCountsAsOpen) {
  InterlockSource broken = []() -> std::optional<bool> {
    throw HardwareFault(FaultCode::DeviceGone, "gpiochip0 line 27 vanished");
  };
  LampGuard guard(bank(), settings(), broken);
  const HardwareFault fault = fault_of([&] { guard.switch_on(0); });
  EXPECT_EQ(fault.code(), FaultCode::Interlock);
  EXPECT_THAT(fault.what(), HasSubstr("the interlock cannot be read (gpiochip0 line 27 vanished)"));
}

TEST_F(LampGuardTest, NoInterlockFittedAllowsLamps) {
  sim::SimOperatorInput no_door(std::nullopt);
  LampGuard guard(bank(), settings(), interlock_of(&no_door));
  EXPECT_NO_THROW(guard.switch_on(0));
}

TEST_F(LampGuardTest, SwitchesEverythingOffWhenTheDoorOpensWhileALampIsOn) {
  sim::SimOperatorInput door(true);
  FaultCatcher catcher;
  LampGuard guard(bank(), settings(), interlock_of(&door), catcher.callback());
  guard.switch_on(4);
  std::this_thread::sleep_for(milliseconds(50));
  const auto opened = steady_clock::now();
  door.set_interlock(false);
  ASSERT_TRUE(eventually([&] { return !catcher.faults().empty(); }));

  const auto off = first_switch(sim_->log(), 4, false, opened);
  ASSERT_TRUE(off);
  EXPECT_LE(ms_between(opened, off->time), 20 + 50) << "within the 20 ms poll period";
  EXPECT_EQ(sim_->contacts(), all_off_state());
  EXPECT_EQ(catcher.faults()[0].code(), FaultCode::Interlock);
  EXPECT_THAT(catcher.faults()[0].what(),
              HasSubstr("the interlock is open while lamp S (channel 4) is on"));
  EXPECT_EQ(guard.switch_log().back().reason, "interlock opened");
  EXPECT_THROW(guard.check(), HardwareFault);
}

// ---- a failing bank ---------------------------------------------------------

TEST_F(LampGuardTest, SwitchesEverythingOffWhenTheBankFailsWhileSwitchingOn) {
  auto failing = bank();
  failing->fail_after_switching_on(6);
  LampGuard guard(std::move(failing), settings());
  const auto before = steady_clock::now();
  const HardwareFault fault = fault_of([&] { guard.switch_on(6); });
  EXPECT_EQ(fault.code(), FaultCode::IoError);
  EXPECT_THAT(fault.what(), HasSubstr("no reply to the switch command")) << "the bank's own fault";

  const std::vector<sim::RelaySwitch> log = sim_->log();
  const auto on = first_switch(log, 6, true, before);
  ASSERT_TRUE(on) << "the board did switch it on";
  const auto off = first_switch(log, 6, false, on->time);
  ASSERT_TRUE(off) << "and the guard switched it off again";
  for (int channel = 0; channel < 8; ++channel) {
    EXPECT_TRUE(first_switch(log, channel, false, on->time)) << "all off, channel " << channel;
  }
  EXPECT_EQ(sim_->contacts(), all_off_state());
  EXPECT_TRUE(guard.channels_on().empty());
  EXPECT_EQ(guard.switch_log().back().reason, "switching failed");
}

TEST_F(LampGuardTest, KeepsRetryingAnAllOffTheBankRefused) {
  auto failing = bank();
  fakes::SharedRelayBank* board = failing.get();
  LampGuard guard(std::move(failing), settings());
  guard.switch_on(2);
  board->fail_all_off(2);  // the requested all-off and the timer's first retry fail
  EXPECT_THROW(guard.all_off(), HardwareFault);
  EXPECT_TRUE(sim_->contacts()[2]) << "the board refused";
  const HardwareFault refused = fault_of([&] { guard.switch_on(2); });
  EXPECT_THAT(refused.what(), HasSubstr("still retrying"));
  ASSERT_TRUE(eventually([&] { return !sim_->contacts()[2]; }, milliseconds(4000)));
  EXPECT_EQ(board->all_off_calls(), 1 + 1 + 2) << "start-up, the request, two retries";
  EXPECT_TRUE(guard.channels_on().empty());
}

TEST_F(LampGuardTest, AnOnTimeTripWhoseAllOffFailsIsReportedOnceAndRetried) {
  auto failing = bank();
  fakes::SharedRelayBank* board = failing.get();
  FaultCatcher catcher;
  LampGuard guard(std::move(failing), settings(milliseconds(100)), {}, catcher.callback());
  board->fail_all_off(2);  // the trip's all-off and the first retry fail
  guard.switch_on(0);
  ASSERT_TRUE(eventually([&] { return !sim_->contacts()[0]; }, milliseconds(4000)));
  EXPECT_EQ(board->all_off_calls(), 1 + 3) << "start-up, the trip, two retries; no busy loop";
  ASSERT_EQ(catcher.faults().size(), 1U);
  EXPECT_EQ(catcher.faults()[0].code(), FaultCode::OnTimeExceeded);
  EXPECT_THAT(catcher.faults()[0].what(), HasSubstr("switching the lamps off failed too"));
}

TEST_F(LampGuardTest, AStuckRelayThatReadsOnAfterSwitchOffIsReported) {
  LampGuard guard(bank(), settings());
  guard.switch_on(1);
  sim_->stick(1);  // welded: the board answers, the contact stays closed
  const HardwareFault fault = fault_of([&] { guard.switch_off(1); });
  EXPECT_EQ(fault.code(), FaultCode::ReadBackMismatch);
  EXPECT_THAT(fault.what(),
              HasSubstr("lamp NE (channel 1) still reads on after it was switched off"));
  EXPECT_TRUE(first_switch(sim_->log(), 7, false)) << "all off was attempted";
  EXPECT_EQ(guard.channels_on(), std::vector<int>{1}) << "still counts as on";
  EXPECT_EQ(fault_of([&] { guard.switch_on(2); }).code(), FaultCode::LampLimit);
}

// ---- the record -------------------------------------------------------------

TEST_F(LampGuardTest, RecordsEverySwitchWithBothClocks) {
  LampGuard guard(bank(), settings());
  const auto steady_before = steady_clock::now();
  const auto system_before = std::chrono::system_clock::now();
  guard.switch_on(1);
  guard.switch_off(1);
  const std::vector<LampSwitchRecord> log = guard.switch_log();
  ASSERT_EQ(log.size(), 8U + 2U);
  const LampSwitchRecord& on = log[8];
  const LampSwitchRecord& off = log[9];
  EXPECT_EQ(on.channel, 1);
  EXPECT_EQ(on.lamp, "NE");
  EXPECT_TRUE(on.on);
  EXPECT_EQ(on.reason, "requested");
  EXPECT_FALSE(off.on);
  EXPECT_GE(on.steady, steady_before);
  EXPECT_LE(on.steady, off.steady);
  EXPECT_GE(on.system, system_before);
  const auto board_on = first_switch(sim_->log(), 1, true);
  ASSERT_TRUE(board_on);
  EXPECT_LE(board_on->time, on.steady) << "recorded once the board took the command";
}

TEST(LampGuardNames, NamesLampsFromTheRigConfig) {
  config::RigConfig rig = default_sim_rig_config();
  rig.lamps[0].relay_channel = 7;  // N on channel 7, NW on channel 0
  rig.lamps[7].relay_channel = 0;
  rig.timing.max_lamps_on = 3;
  rig.timing.max_lamp_on_ms = 9000;
  const LampGuardSettings from_rig = lamp_guard_settings(rig);
  EXPECT_EQ(from_rig.max_lamps_on, 3);
  EXPECT_EQ(from_rig.max_on_time, milliseconds(9000));
  LampGuard guard(std::make_unique<sim::SimRelayBank>(sim::SimRelayParams{}), from_rig);
  EXPECT_EQ(guard.name_of(7), "lamp N (channel 7)");
  EXPECT_EQ(guard.name_of(0), "lamp NW (channel 0)");
}

TEST(LampGuardNames, AChannelWithoutALampIsNamedByNumber) {
  LampGuardSettings bare;
  LampGuard guard(std::make_unique<sim::SimRelayBank>(sim::SimRelayParams{}), bare);
  EXPECT_EQ(guard.name_of(5), "channel 5");
}

}  // namespace
}  // namespace horizon::drivers
