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

TEST_F(SequencerTest, ACaptureWarnsOfAnOldCalibration) {
  // The store dates the calibration two days back.
  store_.reset();
  StoreOptions options;
  options.clock = [] { return std::chrono::system_clock::now() - 48h; };
  store_ = SessionStore::open(dir_.path() / "state", options);
  SequencerSettings settings = fast_settings();
  settings.calibration_warn_age = 24h;
  start(settings);
  calibrate();
  EXPECT_TRUE(events_of("warning").empty());
  const std::string id = capture();
  EXPECT_EQ(store_->session(id).state, kComplete);
  const std::vector<Event> warnings = events_of("warning");
  ASSERT_EQ(warnings.size(), 1U);
  const std::string message = warnings[0].data.at("message");
  EXPECT_NE(message.find("2 days"), std::string::npos) << message;
}

TEST_F(SequencerTest, StatusIsReadFreelyDuringACapture) {
  start();
  calibrate();
  std::atomic<bool> done{false};
  std::atomic<long> reads{0};
  std::vector<std::jthread> readers;
  for (int i = 0; i < 4; ++i) {
    readers.emplace_back([&] {
      while (!done) {
        const nlohmann::json status = to_json(sequencer().status());
        EXPECT_TRUE(status.contains("state"));
        ++reads;
        std::this_thread::sleep_for(100us);  // an API worker's pace, not a spin
      }
    });
  }
  const std::string id = capture();
  done = true;
  readers.clear();
  EXPECT_EQ(store_->session(id).state, kComplete);
  EXPECT_GT(reads.load(), 0);
  // Every state the capture went through, in order, without repeats, back to idle.
  std::vector<std::string> states;
  for (const Event& event : events_of("state")) {
    const std::string state = event.data.at("state");
    const bool ours = event.data.at("id") == id;
    if ((ours || !states.empty()) && (states.empty() || states.back() != state)) {
      states.push_back(state);
    }
  }
  EXPECT_EQ(states,
            (std::vector<std::string>{"waiting_for_operator", "capturing", "processing", "idle"}));
}

TEST_F(SequencerTest, DestroyingTheSequencerMidCaptureLeavesEveryLampOff) {
  start();
  calibrate();
  SequencerSettings slow = fast_settings();
  slow.capture.settle = 300ms;
  start(slow);
  const std::string id = sequencer().start_capture("small-objects");
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (all_lamps_off() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_FALSE(all_lamps_off()) << "no lamp came on";
  sequencer_.reset();
  EXPECT_TRUE(all_lamps_off());
  EXPECT_EQ(store_->session(id).state, kInterrupted);
}

TEST_F(SequencerTest, ALampWaitsForItsDutyCycleBudget) {
  start();
  calibrate();
  // A budget below one step's on-time: a lamp used within the last window
  // must first be off for a whole window.
  LampLedgerParams params;
  params.max_duty_cycle = 0.01;
  params.duty_window = 600ms;
  sequencer_.reset();  // it holds the ledger being replaced
  ledger_ = std::make_unique<LampLedger>(dir_.path() / "hot-lamps.json", kLamps, params);
  start();
  bench_->warm_up();  // the scene's renderer, built on first use, is not the step's time
  // N was on just before the dark frame, whatever the build's speed.
  std::chrono::steady_clock::time_point north_off;
  camera_->set_hook([&](int frame) {
    if (frame == 1) {
      north_off = std::chrono::steady_clock::now();
      ledger_->record("N", north_off - 20ms, north_off);
    }
  });
  const std::string id = capture();
  camera_->set_hook({});
  EXPECT_EQ(store_->session(id).state, kComplete);
  std::optional<std::chrono::steady_clock::time_point> north_on;
  for (const sim::RelaySwitch& entry : relays_->log()) {
    if (entry.channel == channel_of("N") && entry.on && entry.time > north_off && !north_on) {
      north_on = entry.time;
    }
  }
  ASSERT_TRUE(north_on);
  EXPECT_GE(*north_on - north_off, params.duty_window - 5ms);
  bool reported = false;
  for (const Event& event : events_of("progress")) {
    const std::string step = event.data.at("step");
    reported = reported || step.find("lamp N is cooling") != std::string::npos;
  }
  EXPECT_TRUE(reported) << "the status says why the capture waits";
}

}  // namespace
}  // namespace horizon::daemon::testing
