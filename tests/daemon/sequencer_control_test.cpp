// What the sequencer refuses before a job starts, the prompt timeout, and the
// heartbeat in every state.

#include <gtest/gtest.h>

#include <thread>

#include "sequencer_fixtures.hpp"

namespace horizon::daemon::testing {
namespace {

using namespace std::chrono_literals;

template <typename Action>
std::string refusal_of(Action action) {
  try {
    action();
  } catch (const SequencerRefusal& refusal) {
    return refusal.code();
  }
  return "none";
}

void await_prompt(Sequencer& sequencer) {
  for (int i = 0; i < 2500 && !sequencer.status().prompt; ++i) {
    std::this_thread::sleep_for(2ms);
  }
  ASSERT_TRUE(sequencer.status().prompt) << "no prompt came";
}

TEST_F(SequencerTest, ACaptureNeedsACalibration) {
  start();
  EXPECT_EQ(refusal_of([&] { sequencer().start_capture("x"); }), "no_calibration");
  EXPECT_TRUE(store_->sessions().empty());
  EXPECT_EQ(refusal_of([&] { sequencer().resume("2026-01-01T000000-nothing"); }), "not_found");
  EXPECT_EQ(sequencer().status().state, "idle");
}

TEST_F(SequencerTest, ASecondJobWhileOneRunsIsBusy) {
  button_.answer_every_prompt(false);
  start();
  sequencer().start_calibration("first");
  await_prompt(sequencer());
  EXPECT_EQ(refusal_of([&] { sequencer().start_calibration("second"); }), "busy");
  EXPECT_EQ(refusal_of([&] { sequencer().start_capture("x"); }), "busy");
  EXPECT_EQ(store_->calibrations().size(), 1U);
  EXPECT_TRUE(sequencer().cancel());
  wait_idle();
}

TEST_F(SequencerTest, AnUnansweredPromptTimesOut) {
  button_.answer_every_prompt(false);
  SequencerSettings settings = fast_settings();
  settings.prompt_timeout = 150ms;
  start(settings);
  const std::string id = sequencer().start_calibration("bench");
  wait_idle();
  const CalibrationInfo info = store_->calibration(id);
  EXPECT_EQ(info.state, kFailed);
  ASSERT_TRUE(info.failure);
  EXPECT_EQ(info.failure->code, "prompt_timed_out");
  EXPECT_TRUE(all_lamps_off());
  EXPECT_EQ(sequencer().status().last_job->failure->code, "prompt_timed_out");
}

TEST_F(SequencerTest, TheHeartbeatKeepsComingWhileIdleAndWhileAPromptWaits) {
  button_.answer_every_prompt(false);
  start();  // a 40 ms heartbeat interval
  const int idle_start = heartbeats_.load();
  std::this_thread::sleep_for(400ms);
  const int idle_beats = heartbeats_.load() - idle_start;
  EXPECT_GE(idle_beats, 5) << "idle: at least one beat per 40 ms interval, with slack";

  sequencer().start_calibration("bench");
  await_prompt(sequencer());
  const int prompt_start = heartbeats_.load();
  std::this_thread::sleep_for(400ms);
  const int prompt_beats = heartbeats_.load() - prompt_start;
  EXPECT_GE(prompt_beats, 5) << "waiting for the operator";
  EXPECT_EQ(sequencer().status().state, "waiting_for_operator");
  sequencer().cancel();
  wait_idle();
}

}  // namespace
}  // namespace horizon::daemon::testing
