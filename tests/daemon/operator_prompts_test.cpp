// Operator prompts: answered by the API or the bench's button, whichever is
// first; cancel and timeout end them; stale answers are refused.

#include "horizon/daemon/operator_prompts.hpp"

#include <gtest/gtest.h>

#include <future>
#include <thread>

#include "horizon/sim/sim_operator_input.hpp"

namespace horizon::daemon {
namespace {

using namespace std::chrono_literals;

// Waits until a prompt is pending (the asking thread published it).
std::optional<Prompt> await_prompt(const OperatorPrompts& prompts) {
  for (int i = 0; i < 500 && !prompts.pending(); ++i) {
    std::this_thread::sleep_for(2ms);
  }
  return prompts.pending();
}

TEST(OperatorPrompts, TheApiAnswersThePendingPrompt) {
  EventBus events;
  OperatorPrompts prompts(events, nullptr);
  auto outcome = std::async(
      std::launch::async, [&] { return prompts.ask("place_target", "place the target", 10s, {}); });
  const std::optional<Prompt> prompt = await_prompt(prompts);
  ASSERT_TRUE(prompt);
  EXPECT_EQ(prompt->kind, "place_target");
  EXPECT_FALSE(prompts.answer(prompt->id + 1)) << "a stale or foreign id";
  EXPECT_TRUE(prompts.answer(prompt->id));
  EXPECT_EQ(outcome.get(), PromptOutcome::Continue);
  EXPECT_FALSE(prompts.pending());
  const EventBus::Batch batch = events.wait_after(0, 0ms);
  ASSERT_EQ(batch.events.size(), 2U);
  EXPECT_EQ(batch.events[0].type, "prompt");
  EXPECT_EQ(batch.events[0].data.at("message"), "place the target");
  EXPECT_EQ(batch.events[1].type, "prompt_closed");
  EXPECT_EQ(batch.events[1].data.at("outcome"), "continue");
}

TEST(OperatorPrompts, NothingToAnswerWhenNoPromptIsPending) {
  EventBus events;
  OperatorPrompts prompts(events, nullptr);
  EXPECT_FALSE(prompts.answer());
}

TEST(OperatorPrompts, TheBenchButtonAnswersToo) {
  EventBus events;
  sim::SimOperatorInput button;
  OperatorPrompts prompts(events, &button);
  auto outcome = std::async(std::launch::async, [&] {
    return prompts.ask("place_checkerboard", "place the checkerboard", 10s, {});
  });
  ASSERT_TRUE(await_prompt(prompts));
  // A press before the button's reader waits is lost, as with a real button:
  // press again, as a technician would, until the prompt is answered.
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (outcome.wait_for(20ms) != std::future_status::ready &&
         std::chrono::steady_clock::now() < deadline) {
    button.press_continue();
  }
  EXPECT_EQ(outcome.get(), PromptOutcome::Continue);
}

TEST(OperatorPrompts, CancelEndsThePromptAndStopsTheButtonReader) {
  EventBus events;
  sim::SimOperatorInput button;
  OperatorPrompts prompts(events, &button);
  std::stop_source cancel;
  auto outcome = std::async(std::launch::async, [&] {
    return prompts.ask("place_target", "place the target", 60s, cancel.get_token());
  });
  ASSERT_TRUE(await_prompt(prompts));
  const auto start = std::chrono::steady_clock::now();
  cancel.request_stop();
  EXPECT_EQ(outcome.get(), PromptOutcome::Cancelled);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 5s);
}

TEST(OperatorPrompts, NobodyAnsweringIsATimeout) {
  EventBus events;
  OperatorPrompts prompts(events, nullptr);
  EXPECT_EQ(prompts.ask("place_target", "place the target", 20ms, {}), PromptOutcome::TimedOut);
  const EventBus::Batch batch = events.wait_after(1, 0ms);
  ASSERT_EQ(batch.events.size(), 1U);
  EXPECT_EQ(batch.events[0].data.at("outcome"), "timed_out");
}

}  // namespace
}  // namespace horizon::daemon
