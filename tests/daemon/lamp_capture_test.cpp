// One image under one lamp on the sim bench, through the lamp guard: the
// relay log shows each lamp on for exactly its step, and every fault (dead
// bulb, saturation, camera timeout, cancel, interlock) ends with all lamps off
// and the lamp named.

#include "horizon/daemon/lamp_capture.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <thread>

#include "horizon/drivers/sim_rig.hpp"
#include "horizon/sim/sim_operator_input.hpp"

namespace horizon::daemon {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

class LampCaptureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rig_ = drivers::default_sim_rig_config();
    drivers::SimRigOverrides overrides;
    overrides.size = cv::Size(160, 120);
    overrides.scene = "tall-boxes";
    drivers::SimBackends sim = drivers::make_sim_backends(rig_, overrides);
    bench_ = sim.bench;
    bench_->place(sim::Target::Scene);
    relays_ = sim.relays.get();
    camera_ = std::move(sim.camera);
    camera_->open();
    camera_->configure({rig_.camera.exposure_us, rig_.camera.gain, 0, 0, ""});
    guard_ = std::make_unique<drivers::LampGuard>(std::move(sim.relays),
                                                  drivers::lamp_guard_settings(rig_),
                                                  [this] { return door_.interlock_closed(); });
    settings_ = lamp_capture_settings(rig_);
    settings_.settle = 50ms;
    ledger_file_ = std::filesystem::temp_directory_path() /
                   ("horizon-capture-ledger-" + std::to_string(::getpid()) + ".json");
    std::filesystem::remove(ledger_file_);
    ledger_ = std::make_unique<LampLedger>(
        ledger_file_, std::vector<std::string>{"N", "NE", "E", "SE", "S", "SW", "W", "NW"});
  }
  void TearDown() override { std::filesystem::remove(ledger_file_); }

  LampCapture capture() { return LampCapture(*guard_, *camera_, ledger_.get(), settings_); }
  bool all_off() const {
    const std::vector<bool> contacts = relays_->contacts();
    return std::none_of(contacts.begin(), contacts.end(), [](bool on) { return on; });
  }
  // The fault's code, checking that its message names `lamp`.
  template <typename Step>
  std::string fault_of(Step step, const std::string& lamp = "") {
    try {
      step();
    } catch (const CaptureFault& fault) {
      if (!lamp.empty()) {
        EXPECT_NE(std::string(fault.what()).find("lamp " + lamp), std::string::npos)
            << fault.what();
      }
      return fault.code();
    }
    return "none";
  }

  config::RigConfig rig_;
  std::shared_ptr<sim::SimBench> bench_;
  sim::SimRelayBank* relays_ = nullptr;
  std::unique_ptr<sim::SimCamera> camera_;
  sim::SimOperatorInput door_{true};
  std::unique_ptr<drivers::LampGuard> guard_;
  LampCaptureSettings settings_;
  std::filesystem::path ledger_file_;
  std::unique_ptr<LampLedger> ledger_;
};

TEST_F(LampCaptureTest, EachLampIsOnForItsOwnStepOnly) {
  LampCapture step = capture();
  const CapturedImage dark = step.dark({});
  const config::Lamp& lamp = rig_.lamp("E");
  const Clock::time_point before = Clock::now();
  const CapturedImage image = step.under_lamp(lamp, dark, {});
  EXPECT_TRUE(all_off());
  EXPECT_GT(image.mean, dark.mean + 0.01);
  EXPECT_EQ(image.image.size(), cv::Size(160, 120));
  // The board saw E on once, then off, with the settle time and the frame between.
  std::optional<sim::RelaySwitch> on;
  std::optional<sim::RelaySwitch> off;
  for (const sim::RelaySwitch& entry : relays_->log()) {
    if (entry.time < before || entry.channel != lamp.relay_channel) {
      continue;
    }
    if (entry.on && !on) {
      on = entry;
    } else if (!entry.on && on && !off) {
      off = entry;
    }
  }
  ASSERT_TRUE(on);
  ASSERT_TRUE(off);
  EXPECT_GE(off->time - on->time, settings_.settle);
  EXPECT_GE(image.metadata.timestamp, on->time + settings_.settle) << "exposed after settling";
  EXPECT_EQ(ledger_->usage("E").switch_ons, 1U);
  EXPECT_GE(ledger_->usage("E").on_seconds, 0.05);
}

TEST_F(LampCaptureTest, ADeadBulbIsNamedAndLeavesEveryLampOff) {
  LampCapture step = capture();
  const CapturedImage dark = step.dark({});
  relays_->kill_lamp(rig_.lamp("SW").relay_channel);
  EXPECT_EQ(fault_of([&] { step.under_lamp(rig_.lamp("SW"), dark, {}); }, "SW"),
            "lamp_not_lighting");
  EXPECT_TRUE(all_off());
}

TEST_F(LampCaptureTest, ASaturatedImageIsRefused) {
  LampCapture step = capture();
  const CapturedImage dark = step.dark({});
  camera_->inject_overexposure(1, 64.0);
  EXPECT_EQ(fault_of([&] { step.under_lamp(rig_.lamp("N"), dark, {}); }, "N"), "saturated");
  EXPECT_TRUE(all_off());
}

TEST_F(LampCaptureTest, AFrameTimeoutIsRetriedThenAFault) {
  LampCapture step = capture();
  const CapturedImage dark = step.dark({});
  camera_->inject_timeouts(1);
  settings_.frame_timeout = 300ms;
  LampCapture retrying = capture();
  const CapturedImage image = retrying.under_lamp(rig_.lamp("S"), dark, {});
  EXPECT_EQ(image.attempts, 2);
  camera_->inject_timeouts(settings_.frame_retries + 1);
  EXPECT_EQ(fault_of([&] { retrying.under_lamp(rig_.lamp("S"), dark, {}); }, "S"),
            "camera_timeout");
  EXPECT_TRUE(all_off());
}

TEST_F(LampCaptureTest, CancelDuringTheSettleTimeEndsTheStepAtOnce) {
  settings_.settle = 5s;
  LampCapture step = capture();
  CapturedImage dark;
  dark.mean = 0.0;
  std::stop_source cancel;
  std::jthread canceller([&] {
    std::this_thread::sleep_for(30ms);
    cancel.request_stop();
  });
  const Clock::time_point start = Clock::now();
  EXPECT_EQ(fault_of([&] { step.under_lamp(rig_.lamp("W"), dark, cancel.get_token()); }),
            "cancelled");
  EXPECT_LT(Clock::now() - start, 2s);
  EXPECT_TRUE(all_off());
}

TEST_F(LampCaptureTest, AnOpenDoorKeepsTheLampOff) {
  LampCapture step = capture();
  const CapturedImage dark = step.dark({});
  door_.set_interlock(false);
  EXPECT_EQ(fault_of([&] { step.under_lamp(rig_.lamp("NE"), dark, {}); }), "interlock_open");
  EXPECT_TRUE(all_off());
}

}  // namespace
}  // namespace horizon::daemon
