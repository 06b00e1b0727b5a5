// horizon hw-check's logic against the simulated bench (small images, so each
// check takes well under a second), and its verdicts on hand-made statistics.

#include "horizon/tools/hw_check.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/registry.hpp"
#include "horizon/drivers/sim_rig.hpp"
#include "horizon/sim/sim_operator_input.hpp"

namespace horizon::tools {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

config::RigConfig small_sim_rig(double exposure_us = 20000.0) {
  config::RigConfig rig = drivers::default_sim_rig_config();
  auto& camera = std::get<config::SimCamera>(rig.camera.params);
  camera.width = 320;
  camera.height = 240;
  rig.camera.exposure_us = exposure_us;
  rig.timing.lamp_settle_ms = 20;
  return rig;
}

// The sim bench of a rig, its relays under a lamp guard; the test keeps the
// sim relay bank to read its log and to break lamps.
struct Bench {
  explicit Bench(const config::RigConfig& config, drivers::InterlockSource interlock = {})
      : rig(config), backends(drivers::make_sim_backends(rig)), relays(backends.relays.get()) {
    backends.camera->open();
    backends.camera->configure(drivers::camera_settings_of(rig.camera));
    guard = std::make_unique<drivers::LampGuard>(
        std::move(backends.relays), drivers::lamp_guard_settings(rig), std::move(interlock));
  }

  HwCheckReport check(const HwCheckOptions& options, const HwCheckProgress& progress = {}) {
    return run_hw_check({*guard, *backends.camera, nullptr}, rig, options, progress);
  }
  HwCheckReport check() { return check(hw_check_options(rig)); }

  config::RigConfig rig;
  drivers::SimBackends backends;
  sim::SimRelayBank* relays;
  std::unique_ptr<drivers::LampGuard> guard;
};

std::vector<LampVerdict> verdicts(const HwCheckReport& report) {
  std::vector<LampVerdict> out;
  for (const LampCheck& lamp : report.lamps) {
    out.push_back(lamp.verdict);
  }
  return out;
}

std::vector<LampVerdict> all(LampVerdict verdict) {
  return std::vector<LampVerdict>(8, verdict);
}

// ---- on the sim bench -------------------------------------------------------

TEST(HwCheckOnTheSimBench, EveryLampIsOk) {
  Bench bench(small_sim_rig());
  const HwCheckReport report = bench.check();
  ASSERT_EQ(report.lamps.size(), 8U);
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(report.lamps[i].lamp, config::kLampNames[i]);
    EXPECT_EQ(report.lamps[i].channel, static_cast<int>(i));
    EXPECT_GT(report.lamps[i].over_dark, 0.1) << report.lamps[i].lamp;
  }
  EXPECT_EQ(verdicts(report), all(LampVerdict::Ok));
  EXPECT_TRUE(report.notes.empty());
  EXPECT_LT(report.dark.mean, 0.01) << "all lamps off for the dark frame";
  EXPECT_EQ(report.exposure_us, 20000.0);
  ASSERT_EQ(report.devices.size(), 3U);
  EXPECT_THAT(report.devices[0], StartsWith("relays: sim relay bank (8 channels"));
  EXPECT_THAT(report.devices[1], StartsWith("camera: sim camera 320x240"));
  EXPECT_EQ(report.devices[2], "operator input: none fitted");
}

TEST(HwCheckOnTheSimBench, LightsOneLampAtATimeAndLeavesAllOff) {
  Bench bench(small_sim_rig());
  const std::size_t before = bench.relays->log().size();
  bench.check();
  const std::vector<sim::RelaySwitch> log = bench.relays->log();
  // After the dark frame's all-off, each channel in turn goes on, then off.
  std::vector<std::pair<int, bool>> lamp_commands;
  for (std::size_t i = before; i < log.size(); ++i) {
    const bool all_off_sweep = !log[i].on && i + 7 < log.size() && log[i].channel == 0 &&
                               !log[i + 7].on && log[i + 7].channel == 7;
    if (all_off_sweep) {
      i += 7;
      continue;
    }
    lamp_commands.emplace_back(log[i].channel, log[i].on);
  }
  std::vector<std::pair<int, bool>> expected;
  for (int channel = 0; channel < 8; ++channel) {
    expected.emplace_back(channel, true);
    expected.emplace_back(channel, false);
  }
  EXPECT_EQ(lamp_commands, expected);
  EXPECT_EQ(bench.relays->contacts(), std::vector<bool>(8, false));
  EXPECT_FALSE(log.back().on);
}

TEST(HwCheckOnTheSimBench, ReportsADeadLampAndOnlyThatOne) {
  Bench bench(small_sim_rig());
  bench.relays->kill_lamp(5);
  const HwCheckReport report = bench.check();
  std::vector<LampVerdict> expected = all(LampVerdict::Ok);
  expected[5] = LampVerdict::DeadLamp;
  EXPECT_EQ(verdicts(report), expected);
  EXPECT_LT(std::abs(report.lamps[5].over_dark), 0.002);
  ASSERT_FALSE(report.notes.empty());
  EXPECT_THAT(report.notes[0], HasSubstr("dead lamp SW (channel 5)"));
}

TEST(HwCheckOnTheSimBench, AnOverexposedSettingIsSaturated) {
  Bench bench(small_sim_rig(20000.0 * 8));
  const HwCheckReport report = bench.check();
  EXPECT_EQ(verdicts(report), all(LampVerdict::Saturated));
  for (const LampCheck& lamp : report.lamps) {
    EXPECT_GT(lamp.frame.saturated_fraction, 0.01) << lamp.lamp;
    EXPECT_EQ(verdict_text(lamp), "saturated");
  }
  EXPECT_THAT(format_hw_check(report), HasSubstr("shorten camera.exposure_us"));
}

TEST(HwCheckOnTheSimBench, AFarTooShortExposureIsTooDarkAndTheSuggestionWorks) {
  Bench bench(small_sim_rig(20000.0 / 40));
  const HwCheckReport dark = bench.check();
  EXPECT_EQ(verdicts(dark), all(LampVerdict::TooDark));
  double lowest = 1e12;
  for (const LampCheck& lamp : dark.lamps) {
    ASSERT_TRUE(lamp.suggested_exposure_us) << lamp.lamp;
    EXPECT_THAT(verdict_text(lamp), StartsWith("too dark (try exposure "));
    lowest = std::min(lowest, *lamp.suggested_exposure_us);
  }
  // The suggestion, tried: every lamp ok, the bright end near its 70 % target.
  Bench retried(small_sim_rig(lowest));
  const HwCheckReport fixed = retried.check();
  EXPECT_EQ(verdicts(fixed), all(LampVerdict::Ok));
  double brightest_end = 0.0;
  for (const LampCheck& lamp : fixed.lamps) {
    brightest_end = std::max(brightest_end, lamp.frame.bright_end);
  }
  EXPECT_NEAR(brightest_end, 0.7, 0.07);
}

TEST(HwCheckOnTheSimBench, ACameraFaultWhileALampIsOnLeavesAllOff) {
  Bench bench(small_sim_rig());
  HwCheckOptions options = hw_check_options(bench.rig);
  options.frame_timeout = std::chrono::milliseconds(100);
  const auto fail_under_lamp_e = [&](const std::string& step) {
    if (step == "lamp E (channel 2)") {
      bench.backends.camera->inject_timeouts(1);
    }
  };
  try {
    bench.check(options, fail_under_lamp_e);
    FAIL() << "expected the camera's FrameTimeout";
  } catch (const drivers::HardwareFault& fault) {
    EXPECT_EQ(fault.code(), drivers::FaultCode::FrameTimeout);
  }
  const std::vector<sim::RelaySwitch> log = bench.relays->log();
  ASSERT_TRUE(std::any_of(log.begin(), log.end(), [](const sim::RelaySwitch& s) {
    return s.channel == 2 && s.on;
  })) << "lamp E was on when the camera failed";
  EXPECT_EQ(bench.relays->contacts(), std::vector<bool>(8, false));
}

TEST(HwCheckOnTheSimBench, AnOpenInterlockStopsTheCheckWithEveryLampOff) {
  sim::SimOperatorInput door(false);
  Bench bench(small_sim_rig(), drivers::interlock_of(&door));
  try {
    bench.check();
    FAIL() << "expected the guard to refuse";
  } catch (const drivers::HardwareFault& fault) {
    EXPECT_EQ(fault.code(), drivers::FaultCode::Interlock);
    EXPECT_THAT(fault.what(), HasSubstr("lamp N (channel 0)"));
  }
  EXPECT_EQ(bench.relays->contacts(), std::vector<bool>(8, false));
}

// ---- verdicts on hand-made statistics --------------------------------------

HwCheckReport report_of(const std::vector<double>& means, double bright_end = 0.6,
                        double saturated = 0.0) {
  HwCheckReport report;
  report.exposure_us = 10000.0;
  report.dark = {0.01, 0.02, 0.0};
  for (std::size_t i = 0; i < means.size(); ++i) {
    LampCheck lamp;
    lamp.lamp = config::kLampNames[i];
    lamp.channel = static_cast<int>(i);
    lamp.frame = {means[i], bright_end, saturated};
    report.lamps.push_back(lamp);
  }
  return report;
}

TEST(HwCheckVerdicts, ALampFarDimmerThanTheBrightestIsDead) {
  HwCheckReport report = report_of({0.31, 0.28, 0.35, 0.03, 0.30, 0.25, 0.33, 0.29});
  judge_lamps(report, small_sim_rig(), {});
  std::vector<LampVerdict> expected = all(LampVerdict::Ok);
  expected[3] = LampVerdict::DeadLamp;  // 0.02 over dark, under 10 % of 0.34
  EXPECT_EQ(verdicts(report), expected);
  EXPECT_NEAR(report.lamps[2].over_dark, 0.34, 1e-12);
}

TEST(HwCheckVerdicts, UnevenButWorkingLampsAreAllOk) {
  // Lamps a factor of three apart (bulbs of different ages) are not dead.
  HwCheckReport report = report_of({0.31, 0.12, 0.35, 0.15, 0.30, 0.25, 0.33, 0.29});
  judge_lamps(report, small_sim_rig(), {});
  EXPECT_EQ(verdicts(report), all(LampVerdict::Ok));
}

TEST(HwCheckVerdicts, NoLightAtAllMakesEveryLampDeadWithAHint) {
  HwCheckReport report = report_of(std::vector<double>(8, 0.0105), 0.02);
  judge_lamps(report, small_sim_rig(), {});
  EXPECT_EQ(verdicts(report), all(LampVerdict::DeadLamp));
  ASSERT_FALSE(report.notes.empty());
  EXPECT_THAT(report.notes[0], HasSubstr("no lamp lit the scene measurably"));
  EXPECT_THAT(report.notes[0], HasSubstr("10000 µs"));
}

TEST(HwCheckVerdicts, SaturationComesBeforeBrightness) {
  HwCheckReport report = report_of(std::vector<double>(8, 0.5), 1.0, 0.02);
  judge_lamps(report, small_sim_rig(), {});
  EXPECT_EQ(verdicts(report), all(LampVerdict::Saturated));
  HwCheckReport barely = report_of(std::vector<double>(8, 0.5), 1.0, 0.005);
  judge_lamps(barely, small_sim_rig(), {});
  EXPECT_EQ(verdicts(barely), all(LampVerdict::Ok)) << "0.5 % clipped is tolerated";
}

TEST(HwCheckVerdicts, TooDarkSuggestsTheExposureThatPutsTheBrightEndAt70Percent) {
  HwCheckReport report = report_of(std::vector<double>(8, 0.06), 0.1);
  judge_lamps(report, small_sim_rig(), {});
  EXPECT_EQ(verdicts(report), all(LampVerdict::TooDark));
  ASSERT_TRUE(report.lamps[0].suggested_exposure_us);
  EXPECT_DOUBLE_EQ(*report.lamps[0].suggested_exposure_us, 70000.0);  // 10000 * 0.7 / 0.1
  EXPECT_EQ(verdict_text(report.lamps[0]), "too dark (try exposure 70000 µs)");
  EXPECT_THAT(report.notes.back(), HasSubstr("set camera.exposure_us to 70000 µs"));
}

TEST(HwCheckVerdicts, WarnsWhenTheSuggestedExposureDoesNotFitTheOnTimeLimit) {
  HwCheckReport report = report_of(std::vector<double>(8, 0.011), 0.0007);
  report.dark = {0.0, 0.0, 0.0};
  judge_lamps(report, small_sim_rig(), {});
  ASSERT_TRUE(report.lamps[0].suggested_exposure_us);
  EXPECT_DOUBLE_EQ(*report.lamps[0].suggested_exposure_us, 10000000.0);  // 10 s
  EXPECT_THAT(report.notes.back(), HasSubstr("raise camera.gain instead"));
}

TEST(HwCheckVerdicts, TheVerdictsDoNotDependOnTheScenesBrightness) {
  // The same rig over a darker target: every lamp dimmer by the same factor.
  const std::vector<double> lamps{0.31, 0.28, 0.35, 0.03, 0.30, 0.25, 0.33, 0.29};
  HwCheckReport bright = report_of(lamps, 0.8);
  std::vector<double> dimmer;
  for (double mean : lamps) {
    dimmer.push_back(0.01 + (mean - 0.01) * 0.5);
  }
  HwCheckReport dim = report_of(dimmer, 0.4);
  judge_lamps(bright, small_sim_rig(), {});
  judge_lamps(dim, small_sim_rig(), {});
  EXPECT_EQ(verdicts(bright), verdicts(dim));
}

// ---- statistics and the table ----------------------------------------------

TEST(HwCheckStats, LinearMeanBrightEndAndClippedPixels) {
  cv::Mat frame(10, 10, CV_16UC1, cv::Scalar(0));
  frame.rowRange(0, 5).setTo(65535);  // half clipped
  frame.at<std::uint16_t>(9, 9) = 32768;
  config::CameraConfig camera;
  const FrameStats stats = frame_stats(frame, camera, {});
  EXPECT_NEAR(stats.mean, (50 + 32768.0 / 65535) / 100, 1e-6);
  EXPECT_DOUBLE_EQ(stats.saturated_fraction, 0.5);
  EXPECT_DOUBLE_EQ(stats.bright_end, 1.0);
}

TEST(HwCheckStats, UndoesTheResponseAndTheBlackLevel) {
  cv::Mat frame(4, 4, CV_16UC1, cv::Scalar(32768));
  config::CameraConfig camera;
  camera.response.kind = config::ResponseKind::Gamma;
  camera.response.gamma = 2.0;
  camera.black_level = 0.05;
  const FrameStats stats = frame_stats(frame, camera, {});
  EXPECT_NEAR(stats.mean, 0.25 - 0.05, 1e-3);
  EXPECT_EQ(stats.saturated_fraction, 0.0);
}

TEST(HwCheckTable, OneRowPerLampStartingWithItsNameAndEndingWithItsVerdict) {
  HwCheckReport report = report_of({0.31, 0.28, 0.35, 0.01, 0.30, 0.25, 0.33, 0.29});
  report.devices = {"relays: sim", "camera: sim", "operator input: none fitted"};
  judge_lamps(report, small_sim_rig(), {});
  const std::string text = format_hw_check(report);
  EXPECT_THAT(text, HasSubstr("lamp  channel  over dark  bright end  saturated  verdict\n"));
  EXPECT_THAT(text, HasSubstr("N           0     30.0 %      60.0 %     0.00 %  ok\n"));
  EXPECT_THAT(text, HasSubstr("SE          3      0.0 %      60.0 %     0.00 %  dead lamp\n"));
  EXPECT_THAT(text, HasSubstr("  camera: sim\n"));
}

TEST(HwCheckOptionsOfARig, TakesSettleAveragingAndV4l2Discards) {
  config::RigConfig rig = small_sim_rig();
  rig.camera.frames_to_average = 3;
  rig.timing.lamp_settle_ms = 250;
  config::V4l2Camera v4l2;
  v4l2.frames_to_discard = 2;
  rig.camera.params = v4l2;
  const HwCheckOptions options = hw_check_options(rig);
  EXPECT_EQ(options.settle, std::chrono::milliseconds(250));
  EXPECT_EQ(options.frames_to_average, 3);
  EXPECT_EQ(options.extra_frames_to_discard, 2);
}

}  // namespace
}  // namespace horizon::tools
