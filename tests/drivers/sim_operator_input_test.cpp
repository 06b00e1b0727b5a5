// The sim operator controls: a continue button pressed by a test, a door interlock.

#include "horizon/sim/sim_operator_input.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace horizon::sim {
namespace {

using drivers::OperatorAnswer;
using namespace std::chrono_literals;

TEST(SimOperatorInput, APressDuringTheWaitAnswersIt) {
  SimOperatorInput input;
  std::jthread presser([&] {
    std::this_thread::sleep_for(20ms);
    input.press_continue();
  });
  EXPECT_EQ(input.wait_for_continue(5s, {}), OperatorAnswer::Continue);
}

TEST(SimOperatorInput, APressBeforeTheWaitDoesNotCount) {
  SimOperatorInput input;
  input.press_continue();
  EXPECT_EQ(input.wait_for_continue(30ms, {}), OperatorAnswer::TimedOut);
}

TEST(SimOperatorInput, CancellationEndsTheWaitPromptly) {
  SimOperatorInput input;
  std::stop_source stop;
  std::jthread canceller([&] {
    std::this_thread::sleep_for(20ms);
    stop.request_stop();
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(input.wait_for_continue(10s, stop.get_token()), OperatorAnswer::Cancelled);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 5s);
}

TEST(SimOperatorInput, AnswersEveryPromptWhenToldTo) {
  SimOperatorInput input;
  input.answer_every_prompt(true);
  EXPECT_EQ(input.wait_for_continue(0ms, {}), OperatorAnswer::Continue);
  EXPECT_EQ(input.wait_for_continue(0ms, {}), OperatorAnswer::Continue);
}

TEST(SimOperatorInput, ReportsTheInterlock) {
  SimOperatorInput none;
  EXPECT_EQ(none.interlock_closed(), std::nullopt);
  SimOperatorInput door(true);
  EXPECT_EQ(door.interlock_closed(), true);
  door.set_interlock(false);
  EXPECT_EQ(door.interlock_closed(), false);
  EXPECT_NE(door.describe().find("interlock"), std::string::npos);
}

}  // namespace
}  // namespace horizon::sim
