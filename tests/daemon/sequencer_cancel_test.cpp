// Cancel while a lamp is on: every lamp off within 100 ms of the call (the
// relay log's timestamps), the session interrupted; a resume then captures
// exactly the missing images and completes, the earlier images untouched.

#include <gtest/gtest.h>

#include <thread>

#include "sequencer_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

TEST_F(SequencerTest, CancelSwitchesTheLitLampOffAtOnceAndResumeFinishes) {
  start();
  calibrate();
  SequencerSettings slow = fast_settings();
  slow.capture.settle = 300ms;  // a lamp stays on long enough to be caught
  start(slow);
  const std::string id = sequencer().start_capture("small-objects");
  // Wait for the third lamp (E) to be lit.
  const int east = channel_of("E");
  const Clock::time_point deadline = Clock::now() + 30s;
  while (!relays_->contacts()[static_cast<std::size_t>(east)] && Clock::now() < deadline) {
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_TRUE(relays_->contacts()[static_cast<std::size_t>(east)]) << "lamp E never came on";
  const Clock::time_point cancelled = Clock::now();
  EXPECT_TRUE(sequencer().cancel());
  EXPECT_TRUE(all_lamps_off()) << "off when cancel() returns";
  std::optional<Clock::time_point> east_off;
  for (const sim::RelaySwitch& entry : relays_->log()) {
    if (entry.channel == east && !entry.on && entry.time >= cancelled && !east_off) {
      east_off = entry.time;
    }
  }
  ASSERT_TRUE(east_off);
  EXPECT_LT(*east_off - cancelled, 100ms);
  wait_idle();

  SessionInfo info = store_->session(id);
  EXPECT_EQ(info.state, kInterrupted);
  EXPECT_EQ(sequencer().status().state, "idle");
  ASSERT_TRUE(sequencer().status().last_job);
  EXPECT_EQ(sequencer().status().last_job->state, "interrupted");
  EXPECT_FALSE(sequencer().cancel()) << "nothing left to cancel";
  const MissingImages missing = store_->missing_images(id);
  const std::vector<std::string> rest{"E", "SE", "S", "SW", "W", "NW"};
  EXPECT_EQ(missing.target, rest);
  EXPECT_FALSE(missing.dark);
  const auto folder = store_->session_folder(id);
  const auto before = captured_hashes(folder);
  EXPECT_EQ(before.size(), 3U);  // dark, N, NE

  start();  // the short settle again
  const Clock::time_point resumed = Clock::now();
  EXPECT_EQ(sequencer().resume(id), id);
  wait_idle();
  info = store_->session(id);
  ASSERT_EQ(info.state, kComplete) << (info.failure ? info.failure->message : "");
  std::vector<int> expected;
  for (const std::string& lamp : rest) {
    expected.push_back(channel_of(lamp));
  }
  EXPECT_EQ(channels_switched_on(resumed), expected) << "exactly the missing lamps";
  const auto after = captured_hashes(folder);
  EXPECT_EQ(after.size(), 9U);
  for (const auto& [file, hash] : before) {
    EXPECT_EQ(after.at(file), hash) << file << " was rewritten";
  }
  EXPECT_TRUE(std::filesystem::exists(store_->maps_folder(id) / "preview.png"));
  EXPECT_TRUE(all_lamps_off());
}

TEST_F(SequencerTest, ACancelledCalibrationFails) {
  button_.answer_every_prompt(false);
  start();
  const std::string id = sequencer().start_calibration("bench");
  for (int i = 0; i < 1000 && !sequencer().status().prompt; ++i) {
    std::this_thread::sleep_for(2ms);
  }
  EXPECT_EQ(sequencer().status().state, "waiting_for_operator");
  EXPECT_TRUE(sequencer().cancel());
  wait_idle();
  const CalibrationInfo info = store_->calibration(id);
  EXPECT_EQ(info.state, kFailed);
  ASSERT_TRUE(info.failure);
  EXPECT_EQ(info.failure->code, "cancelled");
  EXPECT_TRUE(all_lamps_off());
}

}  // namespace
}  // namespace horizon::daemon::testing
