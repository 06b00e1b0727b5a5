// The calibration job on the sim bench: the white reference under each lamp
// and a dark frame, the checkerboard, the checks, the set stored and current;
// one lamp at a time and every lamp off at the end.

#include <gtest/gtest.h>

#include "sequencer_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

using namespace std::chrono_literals;

TEST_F(SequencerTest, CalibrationStoresEveryImageAndBecomesCurrent) {
  start();
  const auto before = std::chrono::steady_clock::now();
  const std::string id = calibrate();
  const CalibrationInfo info = store_->calibration(id);
  EXPECT_TRUE(info.current);
  EXPECT_TRUE(info.missing.empty());
  EXPECT_EQ(info.white.size(), 8U);
  EXPECT_TRUE(info.dark);
  EXPECT_TRUE(info.checkerboard);
  EXPECT_EQ(info.frame_size, cv::Size(160, 120));
  ASSERT_TRUE(store_->current_calibration());
  EXPECT_EQ(store_->current_calibration()->id, id);

  // The numbers the checks passed on.
  const nlohmann::json& checks = info.checks;
  EXPECT_EQ(checks.at("passed"), true);
  EXPECT_EQ(checks.at("board").at("found"), true);
  EXPECT_EQ(checks.at("board").at("corners"), 9 * 6);
  EXPECT_LE(checks.at("board").at("rms_mm").get<double>(),
            checks.at("board").at("max_rms_mm").get<double>());
  ASSERT_EQ(checks.at("lamps").size(), 8U);
  for (const auto& [lamp, numbers] : checks.at("lamps").items()) {
    EXPECT_GE(numbers.at("share_of_brightest").get<double>(), 0.25) << lamp;
    EXPECT_GT(numbers.at("light_over_dark").get<double>(), 0.01) << lamp;
  }
  EXPECT_LE(checks.at("saturation").at("max_fraction").get<double>(),
            checks.at("saturation").at("limit").get<double>());

  // Each lamp once for its white image in standard order, then N for the board.
  std::vector<int> expected;
  for (const char* lamp : config::kLampNames) {
    expected.push_back(channel_of(lamp));
  }
  expected.push_back(channel_of("N"));
  EXPECT_EQ(channels_switched_on(before), expected);
  EXPECT_TRUE(one_lamp_at_a_time());
  EXPECT_TRUE(all_lamps_off());

  const SequencerStatus status = sequencer().status();
  EXPECT_EQ(status.state, "idle");
  ASSERT_TRUE(status.last_job);
  EXPECT_EQ(status.last_job->state, "complete");
  EXPECT_EQ(status.last_job->kind, JobKind::Calibration);
  const std::vector<Event> done = events_of("job_done");
  ASSERT_EQ(done.size(), 1U);
  EXPECT_EQ(done[0].data.at("state"), "complete");
  EXPECT_EQ(done[0].data.at("job"), "calibration");
  EXPECT_EQ(events_of("prompt").size(), 2U);
  const std::vector<Event> progress = events_of("progress");
  ASSERT_FALSE(progress.empty());
  EXPECT_EQ(progress.back().data.at("images_done"), 10);
  EXPECT_EQ(progress.back().data.at("images_total"), 10);
}

TEST_F(SequencerTest, ABoardOutOfViewFailsTheCalibrationChecks) {
  // The config's board has more corners than the one on the bench: not found.
  rig_.capture.checkerboard.inner_cols = 11;
  start();
  const std::string id = sequencer().start_calibration("bench");
  wait_idle();
  const CalibrationInfo info = store_->calibration(id);
  EXPECT_EQ(info.state, kFailed);
  ASSERT_TRUE(info.failure);
  EXPECT_EQ(info.failure->code, "calibration_check_failed");
  EXPECT_NE(info.failure->message.find("checkerboard"), std::string::npos) << info.failure->message;
  EXPECT_EQ(info.checks.at("board").at("found"), false);
  EXPECT_FALSE(info.current);
  EXPECT_FALSE(store_->current_calibration());
  EXPECT_TRUE(all_lamps_off());
  const std::vector<Event> faults = events_of("fault");
  ASSERT_EQ(faults.size(), 1U);
  EXPECT_EQ(faults[0].data.at("code"), "calibration_check_failed");
}

}  // namespace
}  // namespace horizon::daemon::testing
